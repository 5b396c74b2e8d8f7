"""Alternatives that begin as the one before them did (toolkit.alternatives): the decoder's guard on
an unfinished document, the validator's G210 and find_repeats on a finished one, and a property
that the two readings agree."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import write_drawn_tree
from toolkit.alternatives import earlier_starts, repeated_starts
from toolkit.generators.base import ActionSpec, PortSpec
from toolkit.model.repeats import RepeatGuard, find_repeats, port_values, previous_alternative
from toolkit.tree.xmlsafe import parse_xml

HEAD = '<root BTCPP_format="4"><BehaviorTree ID="MainTree">'
TAIL = "</BehaviorTree></root>"
PLACES = ("room_101", "meeting", "kitchen")
ACTIONS = [ActionSpec("MoveTo", ports=[PortSpec("location", type="location", required=True, values=list(PLACES))]),
           ActionSpec("IsDoorOpen", "condition", ports=[PortSpec("door", type="door", required=True,
                                                                 values=["door_101", "door_meeting"])])]
VALUES = port_values(ACTIONS)
TEXTS = sorted({*PLACES, "room", "_101", "meet", "ing", '"', '"/>', "{", "k"})

#: nav-medium-08 zero-shot, session 25: the second alternative drove to room 101 again
TRIP = '<Sequence><MoveTo location="room_101"/><MoveTo location="meeting"/></Sequence>'


def refused(text: str) -> set[str]:
    rule = RepeatGuard(TEXTS).rule(text, VALUES)
    return set() if rule is None else {TEXTS[i] for i in rule[1]}


def test_a_fallbacks_later_alternative_may_not_begin_as_the_one_before():
    found = refused(HEAD + f'<Fallback>{TRIP}<Sequence><MoveTo location="')
    assert {"room_101", "room"} <= found and not {"meeting", "meet", "kitchen", "k"} & found   # "room" leads only there
    # a leaf alone as the alternative, and one nested deeper as the alternative's first leaf
    assert "room_101" in refused(HEAD + f'<Fallback>{TRIP}<MoveTo location="')
    assert "room_101" in refused(HEAD + f'<ReactiveFallback>{TRIP}<Sequence><Sequence><MoveTo location="')
    # the alternative's second step is not its start: only the plain repeat rule has a say there
    assert refused(HEAD + f'<Fallback>{TRIP}<Sequence><MoveTo location="kitchen"/><MoveTo location="') \
        == {"k", "kitchen"} & set(TEXTS)


def test_a_retry_of_a_single_leaf_and_a_then_branch_are_left_alone():
    assert refused(HEAD + '<Fallback><MoveTo location="room_101"/><MoveTo location="') == set()
    assert refused(HEAD + '<Fallback><MoveTo location="room_101"/><Sequence><MoveTo location="') == set()
    assert refused(HEAD + '<IfThenElse><IsDoorOpen door="door_101"/><MoveTo location="') == set()


def test_an_else_branch_may_not_begin_as_its_then_branch():
    """nav-medium-08 one-shot, session 25: ``IfThenElse(IsDoorOpen door_101, (room_101, meeting),
    room_101)``; with the guard the else branch drives to the meeting room and the task passes."""
    assert "room_101" in refused(HEAD + f'<IfThenElse><IsDoorOpen door="door_101"/>{TRIP}<MoveTo location="')
    leaf_then = HEAD + '<IfThenElse><IsDoorOpen door="door_101"/><MoveTo location="room_101"/><MoveTo location="'
    assert "room_101" in refused(leaf_then)   # an IfThenElse has no retry to leave alone


def test_previous_alternative_reads_only_first_leaves_of_later_alternatives():
    assert previous_alternative(HEAD + f"<Fallback>{TRIP}<Sequence>") == ("MoveTo", [("location", "room_101")])
    assert previous_alternative(HEAD + f"<Fallback>{TRIP}") == ("MoveTo", [("location", "room_101")])
    assert previous_alternative(HEAD + "<Fallback>") is None
    assert previous_alternative(HEAD + f"<Sequence>{TRIP}") is None
    assert previous_alternative(HEAD + f'<IfThenElse><IsDoorOpen door="door_101"/>') is None
    # a leaf written as a pair is a leaf, as a parser reads it: a retry
    assert previous_alternative(HEAD + '<Fallback><MoveTo location="room_101"></MoveTo>') is None


def test_finished_trees_and_the_validator_name_the_same_starts():
    from toolkit.palette import find_palette
    from toolkit.verify.validator import validate_text

    again = HEAD + f'<Fallback>{TRIP}<Sequence><MoveTo location="room_101"/><MoveTo location="kitchen"/>' \
                   f'</Sequence></Fallback>' + TAIL
    [line] = find_repeats(again, VALUES)
    assert line.startswith('this alternative begins with <MoveTo location="room_101"/>')
    assert find_repeats(HEAD + '<Fallback><MoveTo location="room_101"/><MoveTo location="room_101"/></Fallback>'
                        + TAIL, VALUES) == []
    palette = find_palette("mobile_base")
    text = ('<root BTCPP_format="4">\n<BehaviorTree ID="MainTree">\n<IfThenElse>\n<IsDoorOpen door="door_101"/>\n'
            '<Sequence>\n<MoveTo location="room_101"/>\n<MoveTo location="meeting"/>\n</Sequence>\n'
            '<MoveTo location="room_101"/>\n</IfThenElse>\n</BehaviorTree>\n</root>\n')
    report = validate_text(text, palette)
    [warning] = [d for d in report.warnings if d.code == "G210"]
    assert report.valid and warning.line == 9 and warning.path.endswith("IfThenElse/MoveTo")
    assert "the else branch begins with" in warning.message
    retry = text.replace('<IsDoorOpen door="door_101"/>\n', "").replace("IfThenElse", "Fallback")
    assert "G210" in validate_text(retry, palette).codes()
    one = retry.replace('<Sequence>\n<MoveTo location="room_101"/>\n<MoveTo location="meeting"/>\n</Sequence>',
                        '<MoveTo location="room_101"/>')
    assert "G210" not in validate_text(one, palette).codes()   # a retry of one leaf


def test_no_benchmark_reference_tree_begins_an_alternative_as_the_one_before():
    from pathlib import Path

    from toolkit.palette import find_palette
    from toolkit.sim.task import load_task
    from toolkit.sim.world import load_world
    from toolkit.verify.validator import validate_text

    for path in sorted(Path("specs/tasks").glob("*.yaml")):
        task = load_task(path.stem)
        palette = find_palette(task.palette).bind(load_world(task.world).bindings())
        assert "G210" not in validate_text(task.reference_path().read_text(), palette).codes(), path.stem


#: random trees of a sequence, the two fallbacks, an IfThenElse (a condition and two branches) and a
#: decorator over MoveTo leaves, for the property below
_LEAF = st.builds(lambda value, pair: ("MoveTo", value, pair), st.sampled_from(["a", "b"]), st.booleans())
_TREE = st.recursive(_LEAF, lambda inner: st.one_of(
    st.tuples(st.sampled_from(["Sequence", "Fallback", "ReactiveFallback", "Inverter"]),
              st.lists(inner, min_size=1, max_size=3)),
    st.tuples(st.just("IfThenElse"), st.tuples(st.just(("IsDoorOpen", "d", False)), inner, inner).map(list))),
    max_leaves=10)


@settings(max_examples=300, deadline=None)
@given(_TREE)
def test_the_decoder_and_the_finished_tree_agree_on_the_earlier_start(tree):
    """previous_alternative on the text written before each leaf and earlier_starts on the finished
    tree name the same earlier first leaf (or none), for leaves self-closing or written as pairs."""
    out, offsets = [HEAD], []
    write_drawn_tree(tree, out, offsets, lambda name: "door" if name == "IsDoorOpen" else "location")
    text = "".join(out) + TAIL
    document = parse_xml(text)
    earlier = earlier_starts(document, lambda e: e.tag, list)
    found = [e for e in document.iter() if e.tag in ("MoveTo", "IsDoorOpen")]
    assert len(found) == len(offsets)
    for element, (offset, _, _) in zip(found, offsets):
        entry = earlier.get(id(element))
        expected = None if entry is None else (entry[1].tag, sorted(entry[1].attrib.items()))
        got = previous_alternative(text[:offset])
        assert (None if got is None else (got[0], sorted(got[1]))) == expected, text[:offset]
    for parent, leaf in repeated_starts(document, lambda e: e.tag, list, lambda e: dict(e.attrib)):
        assert dict(earlier[id(leaf)][1].attrib) == dict(leaf.attrib) and parent.tag in ("Fallback", "ReactiveFallback", "IfThenElse")
