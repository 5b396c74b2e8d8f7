"""The grammar, the describer and the mention check, without the corpora.

A few hundred trees drawn over each shipped palette (and over a small
inferred one) must all validate against their own action list, execute, and
get a description that mentions every behaviour; the same seed must give the
same trees and texts; and the mention check must catch a description that
drops a behaviour.
"""

from __future__ import annotations

import os
import random

import pytest

from toolkit.palette import find_palette
from toolkit.sim.world import load_world
from toolkit.synth.describe import Undescribable, describe
from toolkit.synth.grammar import InferredSampler, NavSampler, TabletopSampler, document_depth, document_size
from toolkit.synth.mentions import missing_behaviours
from toolkit.synth.pipeline import custom_used, executes, real_skills
from toolkit.tree.parse import parse_document
from toolkit.tree.serialize import serialize
from toolkit.verify.validator import ValidationOptions, validate_text

WORLDS = [("mobile_base", "warehouse", NavSampler), ("mobile_base", "office", NavSampler),
          ("tabletop_manipulator", "tabletop", TabletopSampler)]
PER_WORLD = 80


def _draw(palette_name, world, sampler, seed):
    values = load_world(world).bindings()
    palette = find_palette(palette_name).bind(values)
    rng = random.Random(f"test:{world}:{seed}")
    doc = sampler(rng, values).document()
    return doc, palette, values, describe(doc, palette, rng, palette_name, values)


@pytest.mark.parametrize("palette_name,world,sampler", WORLDS, ids=[w for _, w, _ in WORLDS])
def test_every_drawn_tree_is_valid_executable_and_fully_described(palette_name, world, sampler):
    skills = real_skills(palette_name)
    seen_types = set()
    for i in range(PER_WORLD):
        doc, palette, values, text = _draw(palette_name, world, sampler, i)
        xml = serialize(doc)
        used = custom_used(doc, palette)
        report = validate_text(xml, palette, options=ValidationOptions(actions=frozenset(used)))
        assert report.valid, (xml, [d.format() for d in report.errors])
        assert executes(parse_document(xml), palette), xml
        assert all(palette.get(n).kind not in ("action", "condition") or n in skills for n in used)
        assert missing_behaviours(doc, text, palette, palette_name) == [], (xml, text)
        assert document_size(doc) <= 28 and document_depth(doc) <= 7
        seen_types |= {"SubTree" if n.is_subtree else n.type_id for n, _ in doc.walk()}
    # the patterns the issue asks for all occur
    wanted = {"Fallback", "RetryUntilSuccessful", "ReactiveSequence", "Parallel", "Repeat", "LoopString",
              "Timeout", "SubTree", "IfThenElse"}
    if palette_name == "mobile_base":
        wanted |= {"RecoveryNode", "ReactiveFallback", "MoveTo", "IsDoorOpen"}
    assert wanted <= seen_types, wanted - seen_types


def test_inferred_palette_sampling_uses_only_the_mined_vocabulary():
    actions = {"ComputePath": [{"goal": "{goal}", "path": "{path}"}], "FollowPath": [{"path": "{path}"}],
               "SayHello": [{"text": "hello"}]}
    conditions = {"IsPathValid": [{"path": "{path}"}]}
    from toolkit.infer import infer_palette

    for i in range(60):
        rng = random.Random(f"inferred:{i}")
        doc = InferredSampler(rng, actions, conditions, max_nodes=16, max_depth=6).document()
        palette = infer_palette([parse_document(serialize(doc))])
        assert set(custom_used(doc, palette)) <= set(actions) | set(conditions)
        report = validate_text(serialize(doc), palette,
                               options=ValidationOptions(actions=frozenset(custom_used(doc, palette))))
        assert report.valid
        try:
            text = describe(doc, palette, rng)
        except Undescribable:
            continue
        assert missing_behaviours(doc, text, palette) == [], text
        if "SayHello" in serialize(doc):
            assert '"hello"' in text


def test_same_seed_same_tree_and_text():
    first = [(serialize(d), t) for d, _, _, t in (_draw("mobile_base", "office", NavSampler, i) for i in range(30))]
    again = [(serialize(d), t) for d, _, _, t in (_draw("mobile_base", "office", NavSampler, i) for i in range(30))]
    assert first == again
    assert len({t for _, t in first}) == 30


def test_descriptions_vary_in_words_and_layout():
    texts = [_draw("tabletop_manipulator", "tabletop", TabletopSampler, i)[3] for i in range(80)]
    openings = {t.split(" ")[0] for t in texts}
    assert len(openings) >= 5, openings
    verbs = {w for t in texts for w in ("pick", "grasp", "grab", "lift") if w in t.lower()}
    assert len(verbs) >= 3


XML = """<root BTCPP_format="4"><BehaviorTree ID="MainTree"><Sequence>
  <RetryUntilSuccessful num_attempts="3"><MoveTo location="shelf_a"/></RetryUntilSuccessful>
  <Fallback><MoveTo location="packing"/><MoveTo location="loading"/></Fallback>
</Sequence></BehaviorTree></root>"""


@pytest.mark.parametrize("text,missing", [
    ("Drive to shelf A, retrying up to 3 times in all. Then go to the packing station; if that fails, go to the "
     "loading bay.", []),
    ("Drive to shelf A. Then go to the packing station; if that fails, go to the loading bay.",
     ["RetryUntilSuccessful"]),
    ("Drive to shelf A, retrying up to five times in all. Then go to the packing station; if that fails, go to "
     "the loading bay.", ["num_attempts=3"]),
    ("Drive to shelf A, retrying up to 3 times in all. Then go to the packing station.", ["Fallback", "loading"]),
])
def test_mention_check_catches_a_dropped_behaviour(text, missing):
    values = load_world("warehouse").bindings()
    palette = find_palette("mobile_base").bind(values)
    found = missing_behaviours(parse_document(XML), text, palette, "mobile_base")
    assert all(any(m in f for f in found) for m in missing), found
    assert bool(found) == bool(missing), found


@pytest.mark.parametrize("domain,world,palette_name,sampler,goal", [
    ("navigation", "warehouse", "mobile_base", NavSampler, {"battery_above": 0.0}),
    ("manipulation", "tabletop", "tabletop_manipulator", TabletopSampler, {"holding_nothing": True}),
], ids=["warehouse", "tabletop"])
def test_drawn_trees_run_on_the_simulated_robot(domain, world, palette_name, sampler, goal, monkeypatch):
    """The real skills drive physics for sampled trees: every episode ends without an execution error."""
    monkeypatch.setenv("MUJOCO_GL", os.environ.get("MUJOCO_GL", "osmesa"))
    from toolkit.sim.episode import run_episode
    from toolkit.sim.task import Limits, Task

    values = load_world(world).bindings()
    task = Task(id="synth-probe", domain=domain, world=world, palette=palette_name, description="", goal=goal,
                limits=Limits(40.0, 1500))
    outcomes = []
    for i in range(5):
        doc = sampler(random.Random(f"sim:{world}:{i}"), values).document()
        result = run_episode(serialize(doc), task, seed=0)
        assert result.error is None and result.outcome in ("finished", "tree_failed", "time_limit", "tick_limit"), \
            (serialize(doc), result.outcome, result.error)
        outcomes.append(result.root_status)
    assert "SUCCESS" in outcomes
