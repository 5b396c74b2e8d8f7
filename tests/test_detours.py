"""Stated ways round (toolkit.generators.detours): the reader, the benchmark's and the training
split's trees, and where a way round opens in an answer (toolkit.model.detour)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, strategies as st

from toolkit.generators import request_for_task
from toolkit.generators.detours import detour_targets
from toolkit.generators.prompt import parse_alpaca_input
from toolkit.alternatives import WAYS_ROUND
from toolkit.model.detour import detour_prefix, elements, lacks_way_round
from toolkit.model.grammar import open_elements
from toolkit.palette import find_palette
from toolkit.sim.task import load_task

MOBILE = find_palette("mobile_base")
SETUPS = {"OpenDoor": {"MoveTo": ()}}


def offered(*names):
    return [MOBILE.get(name) for name in names]


DOOR_ACTIONS = ("MoveTo", "IsDoorOpen", "OpenDoor")


@pytest.mark.parametrize("text, actions, targets", [
    ("Go by door A: if the door is shut, open it, and if it's jammed, go round by the north passage instead.",
     DOOR_ACTIONS, ["OpenDoor"]),
    ("The short way is through door A; if that door is shut and will not open, go round by the north passage "
     "instead.", DOOR_ACTIONS, ["OpenDoor"]),
    # "way" is MoveTo's ("FAILURE if ... the way is blocked") as much as "opened" is OpenDoor's
    ("A closed door should be opened; if it cannot be opened, get there the long way round instead.",
     DOOR_ACTIONS, ["MoveTo", "OpenDoor"]),
    ("If the way is blocked, take the other route to the kitchen.", DOOR_ACTIONS, ["MoveTo"]),
    # something may not be there, but nothing fails: left to the model
    ("If box 3 isn't on shelf A, look on shelf B instead.", DOOR_ACTIONS, []),
    # a failure with no way round said
    ("If the door is jammed, stop and wait.", DOOR_ACTIONS, []),
    ("If following the path fails, clear the costmap and plan again.", DOOR_ACTIONS, []),
    # only actions whose palette says when they fail: not a condition, not a Wait
    ("If the door is jammed, go round instead.", ("IsDoorOpen", "Wait"), []),
])
def test_a_way_round_is_read_where_a_step_may_fail(text, actions, targets):
    assert detour_targets(text, offered(*actions)) == targets


def test_the_benchmark_states_a_way_round_in_six_tasks_and_their_references_take_it():
    read = {}
    for path in sorted(Path("specs/tasks").glob("*.yaml")):
        task = load_task(path.stem)
        request = request_for_task(task)
        targets = detour_targets(request.description, request.actions)
        if targets:
            read[task.id] = targets
            assert lacks_way_round(task.reference_path().read_text(encoding="utf-8"), targets) is None
    assert read == {**{name: ["OpenDoor"] for name in ("nav-hard-02", "nav-hard-09", "nav-medium-01", "nav-medium-06")},
                    **{name: ["MoveTo"] for name in ("nav-hard-10", "nav-medium-10")}}


def way_round(element):
    """The next child of the first Fallback (or RecoveryNode) that holds ``element``, or one
    around it, before its last child; or None."""
    while element.parent is not None:
        parent = element.parent
        if parent.name in WAYS_ROUND and parent.children[-1] is not element:
            return parent.children[parent.children.index(element) + 1]
        element = parent
    return None


def _last_leaf(element):
    while element.children:
        element = element.children[-1]
    return element


def test_the_training_split_counts_the_module_gives():
    """188 training descriptions state a way round; the 187 whose tree holds the step all give it
    one: 20 a RecoveryNode's recovery ("if the robot is stuck, move it over to the hall's midpoint
    and carry on from there"), 167 a Fallback's next child, 160 of which end where the part they
    stand in for does."""
    palettes = [find_palette("mobile_base"), find_palette("tabletop_manipulator")]
    read = holding = with_way_round = same_end = recoveries = 0
    for line in Path("datasets/btgen-synth/train.jsonl").read_text(encoding="utf-8").splitlines():
        record = json.loads(line)
        description, names = parse_alpaca_input(record["input"])
        actions = [model for model in (next((p.get(n) for p in palettes if p.get(n)), None) for n in names) if model]
        targets = detour_targets(description, actions)
        if not targets:
            continue
        read += 1
        text = record["output"]
        found = [e for e in elements(text) if e.name in targets]
        if not found:
            continue
        holding += 1
        with_way_round += lacks_way_round(text, targets) is None
        step = next(e for e in found if way_round(e) is not None)
        after = way_round(step)
        node = after.parent.children[after.parent.children.index(after) - 1]
        recoveries += after.parent.name == "RecoveryNode"
        same_end += text[_last_leaf(node).start:_last_leaf(node).end] == text[_last_leaf(after).start:_last_leaf(after).end]
    assert (read, holding, with_way_round, same_end, recoveries) == (188, 187, 187, 160, 20)


def _tree(body: str) -> str:
    return f'<root BTCPP_format="4">\n  <BehaviorTree ID="MainTree">\n{body}  </BehaviorTree>\n</root>'


DOOR = ('{i}<Fallback>\n{i}  <IsDoorOpen door="door_a"/>\n{i}  <OpenDoor door="door_a"/>\n{i}</Fallback>\n')


def _closed(prefix: str, way_round: str | None = None) -> str:
    """``prefix`` with every element still open closed, one per line, after ``way_round`` (the
    model's, where the prefix leaves it to the model)."""
    if way_round is not None:
        prefix += "\n" + way_round
    closing = [f"</{name}>" for name, _ in reversed(open_elements(prefix))]
    return prefix + "\n" + "\n".join(closing)


def test_a_whole_sequence_becomes_the_first_alternative_and_the_way_round_drives_where_it_went():
    text = _tree('    <Sequence>\n      <MoveTo location="door_a_west"/>\n' + DOOR.format(i="      ")
                 + '      <MoveTo location="packing"/>\n    </Sequence>\n')
    prefix = detour_prefix(text, ["OpenDoor"], SETUPS)
    assert prefix == _tree('    <Fallback>\n      <Sequence>\n        <MoveTo location="door_a_west"/>\n'
                           + DOOR.format(i="        ") + '        <MoveTo location="packing"/>\n      </Sequence>\n'
                           '      <MoveTo location="packing"/>\n').split("\n  </BehaviorTree>")[0]
    assert lacks_way_round(_closed(prefix), ["OpenDoor"]) is None


def test_only_the_door_part_of_a_longer_sequence_is_wrapped():
    battery = '      <Fallback>\n        <Inverter>\n          <IsBatteryLow/>\n        </Inverter>\n' \
              '        <Sequence>\n          <GoToDock/>\n          <Charge/>\n        </Sequence>\n      </Fallback>\n'
    text = _tree('    <Sequence>\n' + battery + '      <MoveTo location="door_a_west"/>\n' + DOOR.format(i="      ")
                 + '      <MoveTo location="packing"/>\n    </Sequence>\n')
    prefix = detour_prefix(text, ["OpenDoor"], SETUPS)
    assert prefix.startswith(text[:text.index('      <MoveTo location="door_a_west"/>')] + "      <Fallback>\n        <Sequence>\n")
    assert prefix.endswith('        </Sequence>\n        <MoveTo location="packing"/>')
    assert lacks_way_round(_closed(prefix), ["OpenDoor"]) is None


def test_a_part_that_is_a_fallbacks_last_child_gets_the_way_round_after_it():
    text = _tree('    <Fallback>\n      <IsDoorOpen door="door_a"/>\n      <Sequence>\n'
                 + DOOR.format(i="        ") + '        <GoToDock/>\n      </Sequence>\n    </Fallback>\n')
    prefix = detour_prefix(text, ["OpenDoor"], SETUPS)
    assert prefix == text[:text.index("    </Fallback>\n  </BehaviorTree>") - 1] + "\n      <GoToDock/>"
    door_alone = _tree('    <Sequence>\n      <GoToDock/>\n' + DOOR.format(i="      ") + '    </Sequence>\n')
    assert detour_prefix(door_alone, ["OpenDoor"], SETUPS).endswith('<OpenDoor door="door_a"/>\n        ')


def test_a_step_with_a_way_round_needs_no_other():
    text = _tree('    <Fallback>\n      <Sequence>\n' + DOOR.format(i="        ")
                 + '        <MoveTo location="kitchen"/>\n      </Sequence>\n      <MoveTo location="kitchen"/>\n    </Fallback>\n')
    assert detour_prefix(text, ["OpenDoor", "MoveTo"], SETUPS) is None
    assert detour_prefix(text, ["GoToDock"], SETUPS) is None
    # the door check's own Fallback is no way round: there the door is the last child
    assert lacks_way_round(_tree('    <Sequence>\n' + DOOR.format(i="      ") + '    </Sequence>\n'),
                           ["OpenDoor"]).name == "OpenDoor"


LEAVES = ['<MoveTo location="shelf_a"/>', '<MoveTo location="kitchen"/>', "<GoToDock/>", "<Charge/>",
          '<IsDoorOpen door="door_a"/>']


@given(before=st.lists(st.sampled_from(LEAVES), max_size=4), after=st.lists(st.sampled_from(LEAVES), max_size=4))
def test_any_sequence_round_a_door_gets_a_way_round_and_keeps_its_steps_in_order(before, after):
    """The door check anywhere in a top sequence: the closed prefix gives the door a way round; it
    keeps the old steps up to the end of the part in order, and the way round is the part's
    drive through when it has one."""
    lines = [f"      {leaf}\n" for leaf in before] + [DOOR.format(i="      ")] + [f"      {leaf}\n" for leaf in after]
    text = _tree("    <Sequence>\n" + "".join(lines) + "    </Sequence>\n")
    closed = _closed(detour_prefix(text, ["OpenDoor"], SETUPS), None if after else "<Wait/>")
    assert lacks_way_round(closed, ["OpenDoor"]) is None
    old = [text[e.start:e.end] for e in elements(text) if not e.children]
    new = [closed[e.start:e.end] for e in elements(closed) if not e.children]
    kept = len(before) + 2 + (1 if after else 0)
    assert new == old[:kept] + (old[kept - 1:kept] if after else ["<Wait/>"])


def test_a_drive_is_a_part_on_its_own_and_a_recovery_node_is_a_way_round():
    """A step with no set-up (a drive) is wrapped alone, and the model writes its way round from
    the line break on; the first child of a RecoveryNode has its recovery for a way round."""
    drives = _tree('    <Sequence>\n      <MoveTo location="kitchen"/>\n      <MoveTo location="open_plan"/>\n'
                   '      <MoveTo location="kitchen"/>\n    </Sequence>\n')
    prefix = detour_prefix(drives, ["MoveTo"], SETUPS)
    assert prefix == drives[:drives.index('      <MoveTo location="kitchen"/>')] + \
        '      <Fallback>\n        <MoveTo location="kitchen"/>'
    assert lacks_way_round(_closed(prefix, '<MoveTo location="open_plan"/>'), ["MoveTo"]) is None
    recovery = _tree('    <RecoveryNode number_of_retries="3">\n      <MoveTo location="loading"/>\n'
                     '      <Wait wait_duration="1"/>\n    </RecoveryNode>\n')
    assert detour_prefix(recovery, ["MoveTo"], SETUPS) is None
