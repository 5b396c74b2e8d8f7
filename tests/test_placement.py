"""Cover placement (toolkit.model.placement): the places a missing leaf could open at, and that each
of them gives a well-formed tree with the leaf inside the top node."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from toolkit.model.grammar import closing_suffix, open_elements
from toolkit.generators import request_for_task
from toolkit.model.placement import (before_dependents, insertion_points, misplaced_setup, placed_name, setup_steps,
                                     token_boundaries)
from toolkit.sim.task import load_task
from toolkit.tree.xmlsafe import parse_xml

HEAD = '<root BTCPP_format="4">\n  <BehaviorTree ID="MainTree">\n'

#: nav-medium-09's zero-shot answer up to where it wanted to close the top sequence
ANSWER = (HEAD + '    <Sequence>\n      <MoveTo location="loading"/>\n      <Fallback>\n'
          '        <Sequence>\n          <IsObjectAt object="box_3" location="loading"/>\n'
          '          <MoveTo location="packing"/>\n        </Sequence>\n'
          '        <MoveTo location="packing"/>\n      </Fallback>\n   ')


def test_every_place_inside_the_top_node_is_offered_with_its_indentation():
    points = insertion_points(ANSWER, "GoToDock")
    before = [ANSWER[p.cut:].lstrip().split(None, 1)[0] if not p.at_end else "END" for p in points]
    assert before == ['<MoveTo', '<Fallback>', '<Sequence>', '<IsObjectAt', '<MoveTo', '</Sequence>',
                      '<MoveTo', '</Fallback>', 'END']
    indents = [len(p.continuation) - len(p.continuation.lstrip(" \n")) - 1 for p in points]
    assert indents == [6, 6, 8, 10, 10, 10, 8, 8, 6]
    assert all(ANSWER[p.cut - 1] == ">" and p.continuation.endswith("<GoToDock") for p in points)
    assert [p.at_end for p in points] == [False] * 8 + [True]
    # the place the best fix takes: instead of the second drive to packing, inside the Fallback
    second = points[6]
    assert ANSWER[:second.cut].endswith("</Sequence>") and second.continuation == "\n        <GoToDock"


#: one-shot manip-medium-07's answer up to where the cover guard made it write the Pick it left out
PLACED_FIRST = (HEAD + '    <Sequence>\n      <Fallback>\n        <Sequence>\n          <Inverter>\n'
                '            <IsBinFull bin="bin_red"/>\n          </Inverter>\n'
                '          <Place object="red_small" target="bin_red"/>\n        </Sequence>\n'
                '        <Place object="red_small" target="zone_a"/>\n      </Fallback>\n   ')


def test_a_set_up_step_goes_only_before_what_needs_it():
    """The palette's ``after`` (Place after Pick): a missing Pick has only the places before the
    first Place; a leaf nothing needs, or a tree without a dependent, keeps every place."""
    after = setup_steps(request_for_task(load_task("manip-medium-07")).actions)
    assert after == {"Place": {"Pick": ("object",)}}
    every = insertion_points(PLACED_FIRST, "Pick")
    kept = before_dependents(every, PLACED_FIRST, "Pick", after)
    assert [PLACED_FIRST[p.cut:].lstrip().split(None, 1)[0] for p in kept] == ["<Fallback>", "<Sequence>", "<Inverter>",
                                                                                   "<IsBinFull", "</Inverter>", "<Place"]
    assert not any(p.at_end for p in kept)
    assert before_dependents(every, PLACED_FIRST, "OpenGripper", after) == every
    assert before_dependents(every, PLACED_FIRST.replace("<Place", "<Stack"), "Pick", after) == every
    nav = setup_steps(request_for_task(load_task("nav-hard-08")).actions)
    assert nav["Charge"] == {"GoToDock": ()}


def test_no_place_outside_the_top_node():
    assert insertion_points(HEAD + "    <Sequence", "Pick") == []      # inside the top's own tag
    assert insertion_points(HEAD, "Pick") == []                       # at the frame's level
    assert [p.at_end for p in insertion_points(HEAD + '    <Sequence>\n      <Pick object="a"/>\n', "Place")] \
        == [False, True]


def test_the_leaf_the_guard_opened_is_read_back():
    assert placed_name('\n      <GoToDock/>') == "GoToDock"
    assert placed_name(' <Place object="a"/>') == "Place"
    assert placed_name("</Sequence>") is None


class _CharTokenizer:
    """One token per character: every offset is a boundary."""

    def decode(self, ids, skip_special_tokens=True):
        return "".join(chr(i) for i in ids)


def test_token_boundaries_map_offsets_to_token_counts():
    row = [ord(c) for c in "<a/>"]
    assert token_boundaries(_CharTokenizer(), row) == {0: 0, 1: 1, 2: 2, 3: 3, 4: 4}


# ------------------------------------------------------------------ property: every place is a tree
LEAVES = ("Pick", "Place", "MoveTo")
CONTROLS = ("Sequence", "Fallback", "ReactiveSequence")


@st.composite
def trees(draw, depth=0):
    """(lines of a subtree at ``depth``) with leaves and controls of two or three children."""
    indent = "  " * (depth + 3)
    if depth >= 3 or draw(st.booleans()):
        return [f"{indent}<{draw(st.sampled_from(LEAVES))}/>"]
    name = draw(st.sampled_from(CONTROLS))
    lines = [f"{indent}<{name}>"]
    for _ in range(draw(st.integers(1, 3))):
        lines += draw(trees(depth + 1))
    return lines + [f"{indent}</{name}>"]


@settings(max_examples=60, deadline=None)
@given(children=st.lists(trees(depth=1), min_size=1, max_size=3), leaf=st.sampled_from(("OpenGripper", "GoToDock")))
def test_each_place_gives_a_well_formed_tree_with_the_leaf_inside_the_top(children, leaf):
    body = "\n".join(line for child in children for line in child)
    answer = HEAD + "    <Sequence>\n" + body + "\n   "
    points = insertion_points(answer, leaf)
    # one place before every element and every closing tag inside the top, and the end
    assert len(points) == body.count("<") + 1 and points[-1].at_end
    for point in points:
        text = answer[:point.cut] + point.continuation + "/>"
        document = text + closing_suffix(text)
        root = parse_xml(document)
        top = root.find("BehaviorTree")[0]
        assert top.tag == "Sequence" and len(top.findall(f".//{leaf}")) == 1
        assert [name for name, _ in open_elements(answer[:point.cut])][:3] == ["root", "BehaviorTree", "Sequence"]


def test_a_set_up_step_after_what_needs_it_is_found_with_the_place_to_write_it():
    """One-shot manip-medium-07's finished answer: its lone Pick comes after the fallback whose
    Places need it; the cut is that fallback's line, and the leaf is the Pick's own text."""
    after = {"Place": {"Pick": ("object",)}, "Charge": {"GoToDock": ()}}
    done = PLACED_FIRST + '   <Pick object="red_small"/>\n    </Sequence>\n  </BehaviorTree>\n</root>'
    cut, leaf = misplaced_setup(done, after)
    assert leaf == '<Pick object="red_small"/>' and done[cut:].startswith("      <Fallback>")
    parse_xml(done[:cut] + "      " + leaf + "\n" + done[cut:].replace("      " + leaf + "\n", "", 1))
    # in order, another object's Pick, a set-up inside a control, or a top that is no sequence: nothing
    ordered = HEAD + ('    <Sequence>\n      <Pick object="red_small"/>\n      <Place object="red_small" target="bin_red"/>\n'
                      '      <Pick object="red_small"/>\n    </Sequence>\n  </BehaviorTree>\n</root>')
    assert misplaced_setup(ordered, after) is None
    assert misplaced_setup(done.replace('<Pick object="red_small"/>', '<Pick object="blue_large"/>'), after) is None
    nested = done.replace('<Pick object="red_small"/>', '<Inverter><Pick object="red_small"/></Inverter>')
    assert misplaced_setup(nested, after) is None
    assert misplaced_setup(done.replace("<Sequence>\n      <Fallback>", "<Fallback>\n      <Fallback>", 1)
                           .replace("    </Sequence>\n  </BehaviorTree>", "    </Fallback>\n  </BehaviorTree>"), after) is None
    assert misplaced_setup(done, {}) is None
    charge = HEAD + '    <Sequence>\n      <Charge/>\n      <GoToDock/>\n    </Sequence>\n  </BehaviorTree>\n</root>'
    assert misplaced_setup(charge, after) == (charge.index("      <Charge"), "<GoToDock/>")
    # OpenDoor comes after a MoveTo, but not after any particular one: a later MoveTo is left where it is
    door = HEAD + ('    <Sequence>\n      <OpenDoor door="door_a"/>\n      <MoveTo location="dock"/>\n'
                   '    </Sequence>\n  </BehaviorTree>\n</root>')
    assert misplaced_setup(door, {"OpenDoor": {"MoveTo": ()}}) is None
