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
MANIPULATOR = ("DetectObject", "Pick", "Place", "Stack", "MoveArmTo")


@pytest.mark.parametrize("text, actions, targets", [
    ("Go by door A: if the door is shut, open it, and if it's jammed, go round by the north passage instead.",
     DOOR_ACTIONS, ["OpenDoor"]),
    ("The short way is through door A; if that door is shut and will not open, go round by the north passage "
     "instead.", DOOR_ACTIONS, ["OpenDoor"]),
    # the failing clause decides: "opened" is OpenDoor's, the long way is not MoveTo's failure
    ("A closed door should be opened; if it cannot be opened, get there the long way round instead.",
     DOOR_ACTIONS, ["OpenDoor"]),
    ("If the way is blocked, take the other route to the kitchen.", DOOR_ACTIONS, ["MoveTo"]),
    # a clause that names no step is about what the sentence named before it
    ("Use the meeting room door, opening it when it is shut, and if it stays stuck, go by the other route.",
     DOOR_ACTIONS, ["OpenDoor"]),
    ("If the robot is stuck, move it over to the hall's midpoint and carry on from there.",
     DOOR_ACTIONS + ("Charge",), []),   # "the robot" is no step's own word
    ("If the red cube can't be stacked on the green one, put it in the bin instead.", MANIPULATOR, ["Stack"]),
    ("If the bin cannot take another cube, place the cube in zone B instead.", MANIPULATOR, []),
    ("If the red cube cannot be found, pick up the blue one instead.", MANIPULATOR, []),
    ("Put the jam jar in the bin instead of on the tray.", MANIPULATOR, []),
    ("Drive to the kitchen by way of the hallway, which does not have any doors.", DOOR_ACTIONS, []),
    ("If the battery does not run low, go to the kitchen instead of the dock.", DOOR_ACTIONS + ("Charge",), []),
    # something may not be there, but nothing fails: left to the model
    ("If box 3 isn't on shelf A, look on shelf B instead.", DOOR_ACTIONS, []),
    # a failure with no way round said
    ("If the door is jammed, stop and wait.", DOOR_ACTIONS, []),
    ("If following the path fails, clear the costmap and plan again.", DOOR_ACTIONS, []),
    # only actions whose palette says when they fail: not a condition, not a Wait
    ("If the door is jammed, go round instead.", ("IsDoorOpen", "Wait"), []),
])
def test_a_way_round_is_read_where_a_step_may_fail(text, actions, targets):
    palette = find_palette("tabletop_manipulator") if actions is MANIPULATOR else MOBILE
    assert detour_targets(text, [palette.get(name) for name in actions]) == targets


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
    """96 training descriptions state a way round, and in each the step is there and has one,
    a Fallback's next child that ends where the part it stands in for does (47 that drive alone,
    49 a Sequence by way of another place)."""
    palettes = [find_palette("mobile_base"), find_palette("tabletop_manipulator")]
    read = holding = with_way_round = same_end = recoveries = alone = 0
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
        alone += not after.children
        same_end += text[_last_leaf(node).start:_last_leaf(node).end] == text[_last_leaf(after).start:_last_leaf(after).end]
    assert (read, holding, with_way_round, same_end, recoveries, alone) == (96, 96, 96, 96, 0, 47)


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
                 + DOOR.format(i="        ") + '        <MoveTo location="packing"/>\n      </Sequence>\n    </Fallback>\n')
    prefix = detour_prefix(text, ["OpenDoor"], SETUPS)
    assert prefix == text[:text.index("    </Fallback>\n  </BehaviorTree>") - 1] + '\n      <MoveTo location="packing"/>'
    # the door check alone (GoToDock is no drive of OpenDoor's set-up kind): the way round is its next child
    for door_alone in (text.replace('<MoveTo location="packing"/>', "<GoToDock/>"),
                       _tree('    <Sequence>\n      <GoToDock/>\n' + DOOR.format(i="      ") + '    </Sequence>\n')):
        prefix = detour_prefix(door_alone, ["OpenDoor"], SETUPS)
        assert prefix.endswith('<OpenDoor door="door_a"/>\n' + prefix.rsplit("\n", 2)[1].split("<")[0])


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
    drive through (a MoveTo right after it) when it has one."""
    lines = [f"      {leaf}\n" for leaf in before] + [DOOR.format(i="      ")] + [f"      {leaf}\n" for leaf in after]
    text = _tree("    <Sequence>\n" + "".join(lines) + "    </Sequence>\n")
    through = bool(after) and after[0].startswith("<MoveTo")
    closed = _closed(detour_prefix(text, ["OpenDoor"], SETUPS), None if through else "<Wait/>")
    assert lacks_way_round(closed, ["OpenDoor"]) is None
    old = [text[e.start:e.end] for e in elements(text) if not e.children]
    new = [closed[e.start:e.end] for e in elements(closed) if not e.children]
    through = bool(after) and after[0].startswith("<MoveTo")   # the drive through: OpenDoor's set-up kind
    kept = len(before) + 2 + through
    assert new == old[:kept] + (old[kept - 1:kept] if through else ["<Wait/>"])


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


@pytest.mark.parametrize("body", [
    '<IfThenElse>\n<OpenDoor door="door_a"/>\n<MoveTo location="packing"/>\n<MoveTo location="shelf_a"/>\n</IfThenElse>\n',
    '<RoundRobin>\n<OpenDoor door="door_a"/>\n<MoveTo location="packing"/>\n</RoundRobin>\n',
    '<Sequence>\n<ForceSuccess>\n<OpenDoor door="door_a"/>\n</ForceSuccess>\n<MoveTo location="packing"/>\n</Sequence>\n',
])
def test_other_controls_that_go_on_when_the_step_fails_are_ways_round(body):
    assert lacks_way_round(_tree(body), ["OpenDoor"]) is None


def test_an_answer_not_written_one_element_per_line_gets_no_prefix():
    text = '<root BTCPP_format="4"><BehaviorTree ID="MainTree"><Sequence><MoveTo location="door_a_west"/>' \
           '<Fallback><IsDoorOpen door="door_a"/><OpenDoor door="door_a"/></Fallback><GoToDock/></Sequence>' \
           '</BehaviorTree></root>'
    assert lacks_way_round(text, ["OpenDoor"]) is not None
    assert detour_prefix(text, ["OpenDoor"], SETUPS) is None
