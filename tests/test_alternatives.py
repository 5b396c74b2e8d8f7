"""Alternatives that begin as the one before them did (toolkit.alternatives): the decoder's guard on
an unfinished document, the validator's G210 and find_repeats on a finished one, and a property
that the two readings agree."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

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


def test_the_start_rule_never_costs_an_older_refusal():
    """With two cubes, ``<Stack object="red" on="`` refuses ``red`` (one value in two ports). An
    earlier alternative that began ``<Stack object="red" on="green"/>`` would refuse ``green`` too,
    which would leave nothing to write and switch the guard off; the older refusal stands."""
    cubes = ["red", "green"]
    stack = [ActionSpec("Stack", ports=[PortSpec("object", type="object", required=True, values=cubes),
                                        PortSpec("on", type="object", required=True, values=cubes)])]
    guard = RepeatGuard(["red", "green", '"'])
    text = HEAD + '<Fallback><Sequence><Stack object="red" on="green"/><Stack object="green" on="red"/></Sequence>' \
                  '<Sequence><Stack object="red" on="'
    assert guard.refused_values(text, port_values(stack))[2] == frozenset({"red"})


def test_a_name_or_the_order_of_ports_does_not_hide_a_start():
    """The validator and find_repeats compare leaves without ``name`` and by port: so does the guard."""
    named = HEAD + f'<Fallback><Sequence><MoveTo name="go" location="room_101"/><MoveTo location="meeting"/>' \
                   f'</Sequence><Sequence><MoveTo location="'
    assert "room_101" in refused(named)
    cubes = ["red", "green", "blue"]
    stack = [ActionSpec("Stack", ports=[PortSpec("object", type="object", required=True, values=cubes),
                                        PortSpec("on", type="object", required=True, values=cubes)])]
    guard = RepeatGuard(cubes + ['"'])
    swapped = HEAD + '<Fallback><Sequence><Stack on="green" object="red"/><Stack object="blue" on="red"/></Sequence>' \
                     '<Sequence><Stack object="red" on="'
    assert "green" in guard.refused_values(swapped, port_values(stack))[2]


def test_a_retry_under_single_child_elements_is_a_retry():
    """``<Fallback><Timeout><MoveTo/></Timeout><MoveTo/>`` tries the same leaf again without the time
    limit: a retry, left alone by the guard, find_repeats and G210 alike."""
    for wrapper in ("Timeout", "RetryUntilSuccessful", "Sequence"):
        text = HEAD + f'<Fallback><{wrapper}><MoveTo location="room_101"/></{wrapper}><MoveTo location="'
        assert refused(text) == set(), wrapper
        assert find_repeats(text + 'room_101"/></Fallback>' + TAIL, VALUES) == []
    deeper = HEAD + '<Fallback><Timeout><Sequence><MoveTo location="room_101"/><MoveTo location="meeting"/>' \
                    '</Sequence></Timeout><MoveTo location="'
    assert "room_101" in refused(deeper)   # a composite under the decorator is not a single leaf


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
    for other in ("ReactiveFallback", "AsyncFallback"):
        assert "G210" in validate_text(retry.replace("Fallback", other), palette).codes(), other
    assert "G210" in validate_text(text.replace("IfThenElse", "WhileDoElse"), palette).codes()
    skipped = retry.replace('<MoveTo location="room_101"/>\n</Fallback>',
                            '<MoveTo location="room_101" _skipIf="true"/>\n</Fallback>')
    assert "G210" not in validate_text(skipped, palette).codes()   # a precondition makes it another step
    one = retry.replace('<Sequence>\n<MoveTo location="room_101"/>\n<MoveTo location="meeting"/>\n</Sequence>',
                        '<MoveTo location="room_101"/>')
    assert "G210" not in validate_text(one, palette).codes()   # a retry of one leaf


def test_a_subtree_start_is_named_as_the_tree_writes_it():
    from toolkit.palette import find_palette
    from toolkit.verify.validator import validate_text

    text = ('<root BTCPP_format="4" main_tree_to_execute="MainTree">\n<BehaviorTree ID="MainTree">\n<Fallback>\n'
            '<Sequence>\n<SubTree ID="Leg"/>\n<MoveTo location="meeting"/>\n</Sequence>\n<Sequence>\n'
            '<SubTree ID="Leg"/>\n<MoveTo location="kitchen"/>\n</Sequence>\n</Fallback>\n</BehaviorTree>\n'
            '<BehaviorTree ID="Leg">\n<MoveTo location="room_101"/>\n</BehaviorTree>\n</root>\n')
    [warning] = [d for d in validate_text(text, find_palette("mobile_base")).warnings if d.code == "G210"]
    assert '<SubTree ID="Leg"/>' in warning.message and warning.line == 9


def test_the_training_split_count_the_readme_gives():
    """README "No alternative begins as the one before": 8 of the 7,784 training records (5 under a
    Fallback, 3 under an IfThenElse) begin an alternative as the one before."""
    import json
    from collections import Counter
    from pathlib import Path

    counts, records = Counter(), 0
    for line in Path("datasets/btgen-synth/train.jsonl").read_text(encoding="utf-8").splitlines():
        records += 1
        root = parse_xml(json.loads(line)["output"])
        tags = {parent.tag for parent, _ in repeated_starts(root, lambda e: e.tag, list, lambda e: dict(e.attrib))}
        counts.update(tags)
    assert records == 7784 and counts == Counter({"Fallback": 5, "IfThenElse": 3})


def test_no_benchmark_reference_tree_begins_an_alternative_as_the_one_before():
    from pathlib import Path

    from toolkit.palette import find_palette
    from toolkit.sim.task import load_task
    from toolkit.sim.world import load_world
    from toolkit.verify.validator import validate_text

    for path in sorted(Path("specs/tasks").glob("*.yaml")):
        task = load_task(path.stem)
        palette = find_palette(task.palette).bind(load_world(task.world).bindings())
        report = validate_text(task.reference_path().read_text(), palette)
        assert report.valid and "G210" not in report.codes(), path.stem   # graph checks ran


#: random trees of a sequence, the fallbacks, an IfThenElse (a condition and one or two branches),
#: single-child elements and a decorator over MoveTo leaves (some with a name), for the property below
_LEAF = st.builds(lambda value, pair, named: ("MoveTo", value, pair, named), st.sampled_from(["a", "b"]),
                  st.booleans(), st.booleans())
_TREE = st.recursive(_LEAF, lambda inner: st.one_of(
    st.tuples(st.sampled_from(["Sequence", "Fallback", "ReactiveFallback", "Inverter", "Timeout"]),
              st.lists(inner, min_size=1, max_size=3)),
    st.tuples(st.just("IfThenElse"), st.tuples(st.just(("IsDoorOpen", "d", False, False)), inner, inner).map(list)),
    st.tuples(st.just("IfThenElse"), st.tuples(st.just(("IsDoorOpen", "d", False, False)), inner).map(list))),
    max_leaves=10)
#: the guard's policy for the property: three places, so the rules together never refuse them all
GUARD_VALUES = port_values([ActionSpec("MoveTo", ports=[PortSpec("location", type="location", required=True,
                                                                  values=["a", "b", "c"])])])


def _write(node, out: list, leaves: list) -> None:
    if len(node) == 4:
        name, value, pair, named = node
        leaves.append(sum(map(len, out)))
        port = "door" if name == "IsDoorOpen" else "location"
        attributes = (' name="step"' if named else "") + f' {port}="{value}"'
        out.append(f"<{name}{attributes}></{name}>" if pair else f"<{name}{attributes}/>")
        return
    name, children = node
    out.append(f"<{name}>")
    for child in children:
        _write(child, out, leaves)
    out.append(f"</{name}>")


@settings(max_examples=400, deadline=None)
@given(_TREE)
def test_the_decoder_and_the_finished_tree_agree_on_the_earlier_start(tree):
    """previous_alternative on the text written before each leaf and earlier_starts on the finished
    tree name the same earlier first leaf (or none), for leaves self-closing or written as pairs,
    with or without a name; and where that leaf is a MoveTo, the guard refuses its place there,
    as find_repeats reads the finished tree."""
    out, offsets = [HEAD], []
    _write(tree, out, offsets)
    text = "".join(out) + TAIL
    document = parse_xml(text)
    earlier = earlier_starts(document, lambda e: e.tag, list)
    found = [e for e in document.iter() if e.tag in ("MoveTo", "IsDoorOpen")]
    assert len(found) == len(offsets)
    guard = RepeatGuard(["a", "b", "c", '"'])
    for element, offset in zip(found, offsets):
        entry = earlier.get(id(element))
        expected = None if entry is None else (entry[1].tag, sorted(entry[1].attrib.items()))
        got = previous_alternative(text[:offset])
        assert (None if got is None else (got[0], sorted(got[1]))) == expected, text[:offset]
        if entry is not None and entry[1].tag == "MoveTo":
            refused = guard.refused_values(text[:offset] + '<MoveTo location="', GUARD_VALUES)
            assert refused is not None and entry[1].get("location") in refused[2], text[:offset]
    repeats = [line for line in find_repeats(text, GUARD_VALUES) if "alternative" in line or "else branch" in line]
    starts = repeated_starts(document, lambda e: e.tag, list, lambda e: dict(e.attrib))
    assert len(repeats) == sum(1 for _, leaf in starts if leaf.tag == "MoveTo")   # the world values' leaves
