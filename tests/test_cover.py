"""The cover guard (toolkit.model.cover): what it counts as unused, when it redirects a close, and
how a finished tree whose top node is not a sequence is reopened inside one."""

from __future__ import annotations

import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from toolkit.generators.base import ActionSpec, PortSpec
from toolkit.model.cover import CoverGuard, openable, required_leaves, top_name, unused, wrapped_prefix
from toolkit.tree.xmlsafe import parse_xml

HEAD = '<root BTCPP_format="4">\n  <BehaviorTree ID="MainTree">\n'
TAIL = "  </BehaviorTree>\n</root>"

#: a toy vocabulary: closing and opening tokens with and without indentation, names, whitespace
TOKENS = ["\n", "      ", " </", "</", "\n    </", "<", " <", "<Pick", "<Open", "<OpenGripper", "<Move",
          "/", "/>", "Open", "Gripper", "Door", "Pick", "Sequence", "ArmTo", "<Fallback", "\n      <Open", '"',
          "<Stack", "<Place"]


def guard():
    return CoverGuard(TOKENS)


def ids(*texts):
    return {TOKENS.index(t) for t in texts}


def test_required_leaves_are_the_offered_actions_once_each():
    offered = [ActionSpec("Pick", "action"), ActionSpec("IsHolding", "condition"), ActionSpec("RoundRobin", "control"),
               ActionSpec("Inverter", "decorator"), ActionSpec("Pick", "action"), ActionSpec("Dock", "subtree"),
               ActionSpec("OpenGripper", "action")]
    assert required_leaves(offered) == ("Pick", "Dock", "OpenGripper")


def test_unused_counts_only_whole_element_names():
    text = HEAD + '<Sequence><MoveToPose goal="a"/><Pick object="x"/><OpenGripper/></Sequence>'
    assert unused(text, ["MoveTo", "Pick", "OpenGripper", "Open"]) == ["MoveTo", "Open"]
    assert unused(text + "<MoveTo", ["MoveTo"]) == ["MoveTo"]          # a tag still being written
    assert unused(text + "<MoveTo ", ["MoveTo"]) == []


def test_a_close_of_the_top_sequence_is_redirected_to_a_missing_action():
    text = HEAD + '    <Sequence>\n      <Pick object="blue_large"/>\n      <MoveArmTo pose="bin_blue"/>\n'
    found = guard().redirect(text, ["Pick", "MoveArmTo", "OpenGripper"])
    assert found is not None and found.missing == ("OpenGripper",)
    assert ids(" </", "</", "\n    </") <= found.closing
    assert {i for i, _ in found.openers} == ids("<", " <", "<Open", "<OpenGripper", "\n      <Open")
    # the best-scored opener wins, and the rest of the name comes with it
    scores = torch.full((len(TOKENS),), float("-inf"))
    scores[TOKENS.index("<Open")] = 1.0
    scores[TOKENS.index("<")] = 0.5
    scores[TOKENS.index(" </")] = 9.0
    assert CoverGuard.instead(found, scores) == (TOKENS.index("<Open"), "Gripper")
    scores[TOKENS.index("<OpenGripper")] = 2.0
    assert CoverGuard.instead(found, scores) == (TOKENS.index("<OpenGripper"), "")
    # nothing the grammar allows: no redirect
    assert CoverGuard.instead(found, torch.full((len(TOKENS),), float("-inf"))) is None


def test_a_step_the_repeat_guard_refuses_there_gets_its_set_up_first():
    """A Stack still missing right after a Place (nothing held: the one-handed reading of the
    palette's set-up pairs) is not opened there; its Pick is, and the Stack comes at the next close
    (manip-medium-04 zero-shot, session 25, stacked a cube it had just placed)."""
    from toolkit.model.repeats import repeat_policy

    cubes = ["red_small", "green_medium"]
    actions = [ActionSpec("Pick", ports=[PortSpec("object", type="object", required=True, values=cubes)]),
               ActionSpec("Place", ports=[PortSpec("object", type="object", required=True, values=cubes),
                                          PortSpec("target", type="place", required=True, values=["bin_red"])]),
               ActionSpec("Stack", ports=[PortSpec("object", type="object", required=True, values=cubes),
                                          PortSpec("on", type="object", required=True, values=["red_large"])])]
    policy = repeat_policy(actions, setups={"Place": {"Pick": ("object",)}, "Stack": {"Pick": ("object",)}})
    required = ["Pick", "Place", "Stack"]
    placed = HEAD + '    <Sequence>\n      <Pick object="red_small"/>\n      <Place object="red_small" target="bin_red"/>\n'
    found = guard().redirect(placed, required, policy)
    assert found.missing == ("Pick",) and found.setup and {i for i, _ in found.openers} == ids("<", " <", "<Pick")
    plain = guard().redirect(placed, required)                                # without the policy, as before
    assert plain.missing == ("Stack",) and not plain.setup
    picked = placed + '      <Pick object="green_medium"/>\n'
    assert guard().redirect(picked, required, policy).missing == ("Stack",)
    assert not guard().redirect(picked, required, policy).setup
    # a sequence that ran a Place last hands on nothing held either
    nested = HEAD + ('    <Sequence>\n      <Sequence>\n        <Pick object="red_small"/>\n'
                     '        <Place object="red_small" target="bin_red"/>\n      </Sequence>\n')
    assert openable(nested, ["Stack"], policy) == (("Pick",), True)
    # a set-up the request does not offer is not opened: the missing step, as before
    unoffered = repeat_policy(actions[1:], setups={"Place": {"Pick": ("object",)}, "Stack": {"Pick": ("object",)}})
    assert openable(nested, ["Stack"], unoffered) == (("Stack",), False)
    # where the set-up cannot follow either (a Pick right after a Pick of a cube no Stack takes), the missing ones
    only_green = ActionSpec("Stack", ports=[PortSpec("object", type="object", required=True, values=["green_medium"]),
                                            PortSpec("on", type="object", required=True, values=["red_large"])])
    stuck = HEAD + '    <Sequence>\n      <Pick object="red_small"/>\n'
    strict = repeat_policy([actions[0], only_green], setups={"Stack": {"Pick": ("object",)}})
    assert not strict.fits(stuck, "Stack") and not strict.fits(stuck, "Pick")
    assert openable(stuck, ["Stack"], strict) == (("Stack",), False)


def test_after_a_bare_angle_bracket_the_slash_is_the_close():
    text = HEAD + '    <Sequence>\n      <Pick object="a"/>\n      <'
    found = guard().redirect(text, ["Pick", "OpenGripper"])
    assert found.closing == frozenset(ids("/", "/>"))
    assert found.openers == ((TOKENS.index("Open"), "Open"),)
    # no piece of this vocabulary goes on from "<" toward MoveArmTo: nothing to redirect to
    assert guard().redirect(text, ["Pick", "MoveArmTo"]) is None


@pytest.mark.parametrize("text", [
    HEAD + '    <Sequence>\n      <Pick object="a"/>\n      <OpenGripper/>\n',        # nothing missing
    HEAD + '    <Fallback>\n      <Pick object="a"/>\n',                              # top is no sequence
    HEAD + '    <Sequence>\n      <Fallback>\n        <Pick object="a"/>\n',          # a child, not the top
    HEAD + '    <Sequence>\n',                                                        # no child yet
    HEAD + '    <Sequence>\n      <Pick object="',                                    # inside a value
])
def test_no_redirect_where_a_close_is_not_the_top_sequence_leaving_an_action_out(text):
    assert guard().redirect(text, ["Pick", "OpenGripper"]) is None


def test_nothing_required_no_redirect():
    assert guard().redirect(HEAD + '    <Sequence>\n      <Pick object="a"/>\n', []) is None


TREE = (HEAD + "    <Fallback>\n      <Inverter>\n        <IsBatteryLow/>\n      </Inverter>\n"
        "      <Sequence>\n        <GoToDock/>\n        <Charge/>\n      </Sequence>\n    </Fallback>\n" + TAIL)


def test_a_fallback_top_is_reopened_inside_a_new_sequence():
    prefix = wrapped_prefix(TREE)
    assert prefix.startswith(HEAD + "    <Sequence>\n      <Fallback>\n        <Inverter>\n")
    assert prefix.endswith("      </Fallback>\n      ")
    finished = prefix + '<MoveTo location="packing"/>\n    </Sequence>\n' + TAIL
    root = parse_xml(finished)
    top = root.find("BehaviorTree")[0]
    assert top.tag == "Sequence" and [c.tag for c in top] == ["Fallback", "MoveTo"]
    assert top_name(finished) == "Sequence" and top_name(TREE) == "Fallback"


def test_a_sequence_top_is_not_wrapped():
    assert wrapped_prefix(HEAD + '    <Sequence>\n      <Pick object="a"/>\n    </Sequence>\n' + TAIL) is None
    assert wrapped_prefix("<root/>") is None


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sampled_from(["Fallback", "ReactiveFallback", "Parallel", "Inverter"]), min_size=1, max_size=3),
       st.sampled_from(["", "  ", "    "]))
def test_wrapping_keeps_the_tree_and_adds_one_level(nesting, indent):
    """Property: the wrapped prefix, closed, parses to a Sequence whose one child is the old top node."""
    inner = '<Pick object="a"/>'
    for name in reversed(nesting):
        inner = f"<{name}>\n{inner}\n</{name}>"
    lines = inner.split("\n")
    body = "\n".join(indent + "  " * 2 + line for line in lines)
    document = f'<root BTCPP_format="4">\n{indent}<BehaviorTree ID="MainTree">\n{body}\n{indent}</BehaviorTree>\n</root>'
    prefix = wrapped_prefix(document)
    closed = prefix + "</Sequence>\n" + f"{indent}</BehaviorTree>\n</root>"
    old = parse_xml(document).find("BehaviorTree")[0]
    new = parse_xml(closed).find("BehaviorTree")[0]
    assert new.tag == "Sequence" and len(new) == 1
    from xml.etree.ElementTree import tostring
    assert tostring(new[0]).split() == tostring(old).split()
