"""Trimming what a tree adds after it has said everything the description names (``btgenbot2``'s ``trim``)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, strategies as st

from toolkit.generators import request_for_task
from toolkit.generators.base import ActionSpec, PortSpec
from toolkit.generators.trim import trim_after_coverage
from toolkit.sim.task import load_task
from toolkit.sim.world import load_world
from toolkit.tree.xmlsafe import parse_xml

TASKS = sorted(Path(__file__).resolve().parents[1].joinpath("specs", "tasks").glob("*.yaml"))
OFFICE = load_world("office").bindings()["location"]
MOVE = ActionSpec("MoveTo", ports=[PortSpec("location", type="location", required=True, values=OFFICE)])
DOCK = ActionSpec("GoToDock")


def tree(*leaves: str, top: str = "Sequence") -> str:
    body = "".join(f"\n      {leaf}" for leaf in leaves)
    return (f'<root BTCPP_format="4">\n  <BehaviorTree ID="MainTree">\n    <{top}>{body}\n    </{top}>\n'
            '  </BehaviorTree>\n</root>')


def moves(*places: str) -> list[str]:
    return [f'<MoveTo location="{p}"/>' for p in places]


def test_a_step_after_every_named_place_is_dropped():
    text = "Take the parcel to the meeting room, then come back to reception."
    cut = trim_after_coverage(tree(*moves("meeting", "reception", "kitchen")), text, [MOVE])
    assert cut.dropped == ['<MoveTo location="kitchen"/>']
    assert cut.text == tree(*moves("meeting", "reception"))
    parse_xml(cut.text)


def test_steps_without_a_world_value_stay():
    text = "Go to the kitchen, then dock."
    whole = tree(*moves("kitchen"), "<GoToDock/>", "<Charge/>")
    assert trim_after_coverage(whole, text, [MOVE, DOCK]).dropped == []


def test_a_place_named_twice_must_be_used_twice_before_anything_is_dropped():
    text = "Go to the kitchen, then reception, then back to the kitchen."
    whole = tree(*moves("kitchen", "reception", "kitchen", "meeting"))
    assert trim_after_coverage(whole, text, [MOVE]).dropped == ['<MoveTo location="meeting"/>']
    short = tree(*moves("kitchen", "reception", "meeting"))
    assert trim_after_coverage(short, text, [MOVE]).dropped == []


@pytest.mark.parametrize("text", ["Walk from reception to the kitchen twice.",
                                  "Go to the kitchen and reception, then the same again.",
                                  "Keep going between the kitchen and reception until the battery is low."])
def test_nothing_is_dropped_when_the_description_asks_for_repetition(text):
    whole = tree(*moves("kitchen", "reception", "kitchen", "reception"))
    assert trim_after_coverage(whole, text, [MOVE]).text == whole


def test_only_a_top_sequence_is_trimmed_and_a_tree_that_stops_short_is_kept():
    text = "Go to the kitchen."
    fallback = tree(*moves("kitchen", "meeting"), top="Fallback")
    assert trim_after_coverage(fallback, text, [MOVE]).text == fallback
    short = tree(*moves("meeting"))
    assert trim_after_coverage(short, "Go to the kitchen and reception.", [MOVE]).text == short
    assert trim_after_coverage("<root", text, [MOVE]).text == "<root"      # not a document: left alone


@pytest.mark.parametrize("path", TASKS, ids=lambda p: p.stem)
def test_no_reference_tree_loses_a_step(path):
    """What makes trimming safe to have on by default: every benchmark reference tree comes out whole."""
    task = load_task(path)
    reference = task.reference_path().read_text(encoding="utf-8")
    assert trim_after_coverage(reference, task.description, request_for_task(task).actions).dropped == []


def test_the_benchmark_trees_that_go_on_are_trimmed():
    """Two of the shipped adapter's zero-shot answers, which fail as written and pass trimmed."""
    task = load_task(next(p for p in TASKS if p.stem == "manip-medium-06"))
    answer = tree('<Fallback>\n        <IsObjectOn object="red_small" target="blue_large"/>\n        <Sequence>\n'
                  '          <Pick object="red_small"/>\n          <Stack object="red_small" on="blue_large"/>\n'
                  '        </Sequence>\n      </Fallback>', '<Pick object="red_small"/>')
    cut = trim_after_coverage(answer, task.description, request_for_task(task).actions)
    assert cut.dropped == ['<Pick object="red_small"/>'] and "<Fallback>" in cut.text


@given(st.lists(st.sampled_from(OFFICE[:6]), min_size=1, max_size=8), st.lists(st.sampled_from(OFFICE[:6]),
                                                                                 min_size=1, max_size=4))
def test_trimming_keeps_a_prefix_that_says_everything_and_is_idempotent(used, said):
    text = "Go to " + ", then ".join(f"the {v.replace('_', ' ')}" for v in said) + "."
    whole = tree(*moves(*used))
    cut = trim_after_coverage(whole, text, [MOVE])
    kept = [e.get("location") for e in parse_xml(cut.text).iter("MoveTo")]
    assert len(kept) + len(cut.dropped) == len(used)
    assert used[:len(kept)] == kept
    if cut.dropped:
        assert set(said) <= set(kept)
    assert trim_after_coverage(cut.text, text, [MOVE]).dropped == []


def test_the_only_element_of_a_kept_action_stays():
    """The leaf the cover guard added after every named value is not trimmed away again (one-shot
    manip-medium-07 lost its only ``Pick`` so); one the tree also has earlier still goes."""
    text = "Take the parcel to the meeting room, then come back to reception."
    dock = ActionSpec("GoToDock")
    go_on = tree(*moves("meeting", "reception"), '<Sequence><GoToDock/><MoveTo location="kitchen"/></Sequence>')
    assert trim_after_coverage(go_on, text, [MOVE, dock]).dropped == ["<Sequence>"]
    assert trim_after_coverage(go_on, text, [MOVE, dock], keep=("MoveTo", "GoToDock")).dropped == []
    twice = tree('<Sequence><GoToDock/><MoveTo location="meeting"/></Sequence>', *moves("reception"),
                 '<Sequence><GoToDock/><MoveTo location="kitchen"/></Sequence>')
    assert trim_after_coverage(twice, text, [MOVE, dock], keep=("GoToDock",)).dropped == ["<Sequence>"]
