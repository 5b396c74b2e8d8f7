"""Which cube goes on which, read from a description, and the Stack and Pick ports it grounds."""

from __future__ import annotations

import json
import random
import re
from pathlib import Path

import pytest
from hypothesis import given, strategies as st

from toolkit.generators import ActionSpec, PortSpec, request_for_task
from toolkit.generators.prompt import parse_alpaca_input
from toolkit.generators.stacks import grounded_stacks, read_stacks
from toolkit.model.placement import setup_steps
from toolkit.model.repeats import find_repeats, repeat_policy
from toolkit.sim.task import load_task, tasks_dir
from toolkit.synth import motifs
from toolkit.synth.words import value_forms

ROOT = Path(__file__).resolve().parents[1]
CUBES = [f"{colour}_{size}" for colour in ("red", "green", "blue", "yellow") for size in ("small", "medium", "large")]
PLACES = [f"bin_{colour}" for colour in ("red", "green", "blue", "yellow")] + ["zone_a", "zone_b", "corner"] \
    + [f"spot_{i}" for i in range(1, 9)]


def tabletop_actions() -> list[ActionSpec]:
    cube = lambda name: PortSpec(name, type="object", required=True, values=list(CUBES))   # noqa: E731
    return [ActionSpec("Pick", ports=[cube("object")]),
            ActionSpec("Place", ports=[cube("object"), PortSpec("target", type="place", required=True,
                                                                values=PLACES + CUBES)]),
            ActionSpec("Stack", ports=[cube("object"), cube("on")]),
            ActionSpec("MoveArmTo", ports=[PortSpec("pose", type="pose", required=True, values=["home", "ready"])])]


def said(cube: str) -> str:
    return value_forms(cube)[0]


@pytest.mark.parametrize("text, goals, facts", [
    ("Put the small red cube on top of the large blue cube.", [("red_small", "blue_large")], []),
    ("Stack the medium green cube on the large red cube, then the small yellow cube onto the medium green cube.",
     [("green_medium", "red_large"), ("yellow_small", "green_medium")], []),
    ("The small red cube belongs on top of the large blue cube. Check first.", [("red_small", "blue_large")], []),
    ("Build a tower: the large red cube at the bottom, the medium green cube on it and the small yellow cube "
     "on top, then bring the arm back home.", [("green_medium", "red_large"), ("yellow_small", "green_medium")], []),
    ("Build a three-cube tower in zone B: the large yellow cube at the bottom, the medium green cube in the middle "
     "and the small red cube on top.", [("green_medium", "yellow_large"), ("red_small", "green_medium")], []),
    ("Swap them: the large red cube stays where it is at the bottom, the small yellow cube goes in the middle "
     "and the medium green cube on top.", [("yellow_small", "red_large"), ("green_medium", "yellow_small")], []),
    ("The small yellow cube on top, the medium green one in the middle and the large red one at the bottom.",
     [("green_medium", "red_large"), ("yellow_small", "green_medium")], []),
    ("Stack a tower on the large red cube: the medium green cube, then the small yellow cube on top, in that order.",
     [("green_medium", "red_large"), ("yellow_small", "green_medium")], []),
    ("Build a stack with the large red cube as its base and the medium green cube above it.",
     [("green_medium", "red_large")], []),
    ("Grasp the small green cube, then put it on top of the medium blue cube.", [("green_small", "blue_medium")], []),
    ("Lift the large blue cube and then put it into the red bin. Then grab the small red cube and stack it on the "
     "large blue cube.", [("red_small", "blue_large")], []),
    # the table as it is: verbs of state, also carried on by ellipsis
    ("Some cubes are piled on others: the small red one sits on the large blue one and the medium blue one on the "
     "large yellow one, so clear them. Then put the medium green cube on top of the large yellow cube.",
     [("green_medium", "yellow_large")], [("red_small", "blue_large"), ("blue_medium", "yellow_large")]),
    ("The small red cube is sitting on top of the large blue cube; put it in the red bin.", [],
     [("red_small", "blue_large")]),
])
def test_stacking_statements_are_read(text, goals, facts):
    reading = read_stacks(text, CUBES)
    assert reading.goals == goals and reading.facts == facts


@pytest.mark.parametrize("text", [
    "Put the small red cube in the red bin and the large blue cube on spot 5.",       # places, not cubes
    "Don't put the medium green cube on the large blue cube.",                        # told not to
    "Never stack the small red cube on the large red cube.",
    "Careful, one of the small cubes is sitting on top of a large one.",              # no cube named
    "Pick up the small red cube and the large blue cube.",                            # nothing on anything
    "If the small yellow cube is not on the large blue cube, tell me.",
])
def test_sentences_that_ask_for_no_stack(text):
    assert read_stacks(text, CUBES).goals == []


TEMPLATES = (
    "Build a tower: {0} at the bottom, {1} in the middle and {2} on top.",
    "Make a stack with {0} at the bottom, {1} in the middle and {2} on top.",
    "Stack a tower on {0}: {1}, then {2} on top, in that order.",
    "Build a stack with {0} as its base and {1}, then {2} above it.",
    "Put {1} on top of {0}, and {2} on top of {1}.",
    "{2} on top, {1} in the middle and {0} at the bottom: build that tower.",
    "Grasp {1}, then put it on top of {0}, then lift {2} and stack it on {1}.",
)


@given(st.lists(st.sampled_from(CUBES), min_size=3, max_size=3, unique=True), st.sampled_from(TEMPLATES))
def test_any_three_cubes_in_any_phrasing_are_read_bottom_up(cubes, template):
    text = template.format(*(said(c) for c in cubes))
    text = text[0].upper() + text[1:]
    assert read_stacks(text, CUBES).goals == [(cubes[1], cubes[0]), (cubes[2], cubes[1])], text


def test_every_tower_motif_reads_as_its_tree():
    """The training data's towers (:func:`toolkit.synth.motifs.tower`): the pairs read from each
    description are the tree's Stack elements, in order."""
    for i in range(200):
        tree, text = motifs.tower(random.Random(f"stacks:{i}"), None)
        xml = motifs.to_xml(tree)
        pairs = re.findall(r'<Stack object="([^"]+)" on="([^"]+)"', xml)
        assert read_stacks(text, CUBES).goals == pairs, (text, xml)


def test_every_stack_in_the_training_data_is_stated_and_no_pick_is_refused():
    """Over the committed records whose tree stacks a cube on another: every such pair is one the
    reader finds, and the grounded Pick offers every cube the tree picks. Grounding would refuse
    none of these trees (457 records)."""
    checked = 0
    for name in ("train.jsonl", "test.jsonl"):
        for line in (ROOT / "datasets" / "btgen-synth" / name).open(encoding="utf-8"):
            record = json.loads(line)
            if "<Stack " not in record["output"] or "Repair" in record["output"]:
                continue
            description, _ = parse_alpaca_input(record["input"])
            actions, together = grounded_stacks(description, tabletop_actions())
            stated = {(c["object"], c["on"]) for c in together.get("Stack", ())}
            pairs = set(re.findall(r'<Stack object="([^"{]+)" on="([^"{]+)"', record["output"]))
            assert pairs <= stated, (record["id"], description, pairs, stated)
            pickable = set(next(a for a in actions if a.name == "Pick").ports[0].values)
            assert set(re.findall(r'<Pick object="([^"{]+)"', record["output"])) <= pickable, record["id"]
            checked += 1
    assert checked >= 400


def manipulation_tasks():
    return sorted(path.stem for path in tasks_dir().glob("manip-*.yaml"))


@pytest.mark.parametrize("task_id", manipulation_tasks())
def test_reference_trees_survive_stack_grounding(task_id):
    """Each benchmark reference tree stacks only stated pairs, picks only offered cubes, and after
    each Pick places or stacks the cube it holds (the repeat guard's set-up rule)."""
    task = load_task(task_id)
    request = request_for_task(task)
    actions, together = grounded_stacks(request.description, request.actions)
    reference = (ROOT / "specs" / "tasks" / task.reference).read_text(encoding="utf-8")
    stated = {(c["object"], c["on"]) for c in together.get("Stack", ())}
    pairs = set(re.findall(r'<Stack object="([^"{]+)" on="([^"{]+)"', reference))
    if stated:
        assert pairs <= stated
    pick = next((a for a in actions if a.name == "Pick"), None)
    if pick is not None:
        assert set(re.findall(r'<Pick object="([^"{]+)"', reference)) <= set(pick.ports[0].values)
    policy = repeat_policy(actions, setups=setup_steps(request.actions))
    assert find_repeats(reference, policy) == []


def test_stack_grounding_narrows_the_ports_and_keeps_the_base_in_place():
    text = ("Build a tower: the large red cube at the bottom, the medium green cube on it and the small yellow cube "
            "on top.")
    actions, together = grounded_stacks(text, tabletop_actions())
    assert together == {"Stack": [{"object": "green_medium", "on": "red_large"},
                                  {"object": "yellow_small", "on": "green_medium"}]}
    ports = {a.name: {p.name: p.values for p in a.ports} for a in actions}
    assert {k: set(v) for k, v in ports["Stack"].items()} == {"object": {"green_medium", "yellow_small"},
                                                               "on": {"green_medium", "red_large"}}
    assert "red_large" not in ports["Pick"]["object"]                 # the base stays where it is
    # with a place named, the base may be moved there first
    actions, _ = grounded_stacks(text.replace("Build a tower:", "Build a tower in zone B:"), tabletop_actions())
    assert "red_large" in next(a for a in actions if a.name == "Pick").ports[0].values
    # nothing stated, nothing changed
    unchanged, together = grounded_stacks("Put the small red cube in the red bin.", tabletop_actions())
    assert together == {} and [a.ports for a in unchanged] == [a.ports for a in tabletop_actions()]


def test_every_stated_stacking_is_built_in_the_data_and_in_the_references():
    """README "Stacks as the operator says them": every record of the committed data whose
    description states a stacking (457) stacks each stated pair somewhere in its tree, and so does
    every benchmark reference tree; a tree that leaves one out is decoded again with it."""
    records = 0
    for name in ("train.jsonl", "test.jsonl"):
        for line in (ROOT / "datasets" / "btgen-synth" / name).open(encoding="utf-8"):
            record = json.loads(line)
            if "Stack" not in record["input"]:
                continue
            description, _ = parse_alpaca_input(record["input"])
            _, together = grounded_stacks(description, tabletop_actions())
            stated = {(c["object"], c["on"]) for c in together.get("Stack", ())}
            if stated:
                records += 1
                assert stated <= set(re.findall(r'<Stack object="([^"{]+)" on="([^"{]+)"', record["output"])), \
                    record["id"]
    assert records == 457
    for task_id in manipulation_tasks():
        task = load_task(task_id)
        request = request_for_task(task)
        _, together = grounded_stacks(request.description, request.actions)
        reference = (ROOT / "specs" / "tasks" / task.reference).read_text(encoding="utf-8")
        built = set(re.findall(r'<Stack object="([^"{]+)" on="([^"{]+)"', reference))
        assert {(c["object"], c["on"]) for c in together.get("Stack", ())} <= built, task_id


#: manip-medium-04 one-shot, session 27: the middle cube of the tower left out, the top one stacked twice
TOWER = """<root BTCPP_format="4">
  <BehaviorTree ID="MainTree">
    <Sequence>
      <Pick object="yellow_large"/>
      <Place object="yellow_large" target="zone_b"/>
      <Pick object="red_small"/>
      <Stack object="red_small" on="green_medium"/>
      <Fallback>
        <IsHolding/>
        <MoveArmTo pose="home"/>
      </Fallback>
    </Sequence>
  </BehaviorTree>
</root>"""


def test_a_left_out_stacking_goes_bottom_up_between_the_steps_of_a_sequence():
    """green on yellow: anywhere before the stack that puts red on green (yellow is placed, not
    stacked), but not right after a Pick (the hand is full) and never inside the Fallback (another
    alternative, not a step); blue on red only after red is on green."""
    from toolkit.model.placement import stack_points

    points = stack_points(TOWER, "green_medium", "yellow_large")
    before = [TOWER[p.cut:].split("\n", 2)[1].strip() for p in points]
    assert before == ['<Pick object="yellow_large"/>', '<Pick object="red_small"/>']   # never with a cube held
    assert points[-1].continuation == ('\n      <Pick object="green_medium"/>'
                                       '\n      <Stack object="green_medium" on="yellow_large"/>')
    # blue on red: only after red is on green
    later = stack_points(TOWER, "blue_small", "red_small")
    assert [TOWER[p.cut:].split("\n", 2)[1].strip() for p in later] == ["<Fallback>", "</Sequence>"]
