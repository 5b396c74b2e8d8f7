"""The repeat guard: world values that would make a leaf repeat itself are refused, nothing else."""

from __future__ import annotations

import os

from hypothesis import given, settings
from hypothesis import strategies as st

from toolkit.generators.base import ActionSpec, PortSpec
from tests.conftest import write_drawn_tree
from toolkit.model.repeats import SEQUENCES, RepeatGuard, find_repeats, port_values, previous_sibling, repeat_policy

HEAD = '<root BTCPP_format="4"><BehaviorTree ID="MainTree">'
PLACES = ("hall_west", "hall_east", "hall_east_end", "dock")
CUBES = ("red_large", "red_small", "green_medium")
ACTIONS = [ActionSpec("MoveTo", ports=[PortSpec("location", type="location", required=True, values=list(PLACES))]),
           ActionSpec("Stack", ports=[PortSpec("object", type="object", required=True, values=list(CUBES)),
                                      PortSpec("on", type="object", required=True, values=list(CUBES))]),
           ActionSpec("Wait", ports=[PortSpec("wait_duration", type="double", required=True)])]
VALUES = port_values(ACTIONS)
#: a vocabulary with whole values, pieces of them, characters and tokens that run past the quote
TEXTS = sorted({*PLACES, *CUBES, "hall", "_east", "_end", "_west", "red", "_large", "_small", "h", "e", "_",
                '"', '"/>', 'end"', 'end"/>', '_large"', "{", "{cube}", "1", ".0",
                "Go", "To", "Dock", "GoTo", "GoToDock", "Dock/>", "Open", "OpenDoor", "Door", " door", "Move",
                "MoveTo", "Wait", "Fall", "back", "/", "/>", ">", " "})


def refused(text: str, values=VALUES) -> set[str]:
    rule = RepeatGuard(TEXTS).rule(text, values)
    assert rule is None or rule[0] == "refuse"
    return set() if rule is None else {TEXTS[i] for i in rule[1]}


def test_a_sequence_refuses_the_value_that_repeats_the_previous_leaf():
    text = HEAD + '<Sequence><MoveTo location="hall_west"/><MoveTo location="hall_east_end"/><MoveTo location="'
    assert refused(text) == {"hall_east_end"}
    # a piece shared with an allowed value stays; the one that only leads to the repeat goes
    assert refused(text + "hall_east") == {"_", "_end"}
    assert '"' not in refused(text + "hall_east")  # hall_east itself is still a place to go


def test_only_the_previous_sibling_counts_and_only_in_sequences():
    back = HEAD + '<Sequence><MoveTo location="dock"/><MoveTo location="hall_west"/><MoveTo location="'
    assert refused(back) == {"hall_west"}  # going back to the dock is a trip, not a repeat
    for parent in ("Fallback", "ReactiveFallback", "Parallel"):  # under a fallback a repeat is a retry
        assert refused(HEAD + f'<{parent}><MoveTo location="dock"/><MoveTo location="') == set()
    nested = HEAD + '<Sequence><MoveTo location="dock"/><Sequence><MoveTo location="'
    assert refused(nested) == {"dock"}  # a sequence's first child runs right after what ran before it
    assert refused(HEAD + '<Fallback><MoveTo location="dock"/><Sequence><MoveTo location="') == set()
    after_control = HEAD + '<Sequence><Fallback><MoveTo location="dock"/><Wait wait_duration="1"/></Fallback>' \
                           '<MoveTo location="'
    assert refused(after_control) == set()


def test_a_node_does_not_name_one_value_twice():
    text = HEAD + '<Sequence><Stack object="red_large" on="'
    assert refused(text) == {"red_large"}
    assert refused(text + "red") == {"_large", '_large"'}


def test_numbers_pointers_and_lone_values_are_left_alone():
    assert refused(HEAD + '<Sequence><Wait wait_duration="1.0"/><Wait wait_duration="') == set()
    assert refused(HEAD + '<Sequence><Stack object="red_large" on="{') == set()
    lone = {"MoveTo": {"location": frozenset({"dock"})}}
    assert refused(HEAD + '<Sequence><MoveTo location="dock"/><MoveTo location="', lone) == set()
    assert refused(HEAD + '<Sequence><MoveTo location="dock"/>') == set()  # between elements


def test_previous_sibling_is_the_last_leaf_closed_in_the_open_element():
    assert previous_sibling(HEAD + '<Sequence><A x="1"/><B y="2"/>') == ("Sequence", "B", [("y", "2")])
    assert previous_sibling(HEAD + '<Sequence><A x="1"/><Fallback><C/></Fallback>') is None
    assert previous_sibling(HEAD + '<Sequence><Fallback><C/></Fallback><D/>') == ("Sequence", "D", [])
    assert previous_sibling(HEAD + "<Sequence>") is None


def test_under_a_sequence_the_previous_sibling_is_what_ran_right_before():
    """A sequence that succeeded ran its last leaf last, however deep, and a sequence's first child
    runs right after what ran before it; a Fallback's last leaf may not have run, and under a
    Fallback the closed sequence is only an alternative."""
    inner = '<Sequence><Pick object="red_small"/><Place object="red_small" target="bin_red"/></Sequence>'
    assert previous_sibling(HEAD + f"<Sequence>{inner}") == \
        ("Sequence", "Place", [("object", "red_small"), ("target", "bin_red")])
    assert previous_sibling(HEAD + '<Sequence><Sequence><ReactiveSequence><A x="1"/></ReactiveSequence></Sequence>') \
        == ("Sequence", "A", [("x", "1")])
    assert previous_sibling(HEAD + f"<Fallback>{inner}") is None
    assert previous_sibling(HEAD + '<Sequence><Sequence><Fallback><C/></Fallback></Sequence>') is None
    policy = repeat_policy(HELD_ACTIONS, setups=SETUPS)
    stacked = HEAD + f'<Sequence>{inner}<Stack object="red_small" on="red_large"/></Sequence></BehaviorTree></root>'
    assert any("which left nothing held" in line for line in find_repeats(stacked, policy))
    picked = HEAD + ('<Sequence><Sequence><Pick object="red_small"/></Sequence>'
                     '<Place object="green_medium" target="bin_red"/></Sequence></BehaviorTree></root>')
    assert any('does not take object="red_small"' in line for line in find_repeats(picked, policy))
    assert refused(HEAD + '<Sequence><Sequence><Pick object="red_small"/></Sequence><Place object="', policy) \
        == {"red_large", "green_medium"}
    assert previous_sibling(HEAD + '<Sequence><A x="1"/><ReactiveSequence><Sequence>') == ("Sequence", "A", [("x", "1")])
    assert previous_sibling(HEAD + '<Sequence><A x="1"/><Fallback>') is None
    assert previous_sibling(HEAD + '<Fallback><A x="1"/><Sequence>') is None
    assert refused(HEAD + '<Sequence><Pick object="red_small"/><Sequence><Place object="', policy) \
        == {"red_large", "green_medium"}
    again = HEAD + ('<Sequence><Pick object="red_small"/><Sequence><Pick object="red_small"/>'
                    '<Place object="red_small" target="bin_red"/></Sequence></Sequence></BehaviorTree></root>')
    assert any("still held" in line for line in find_repeats(again, policy))


#: random trees of sequences, a fallback and a decorator over leaves, for the property below
_LEAF = st.builds(lambda name, value, pair: (name, value, pair), st.sampled_from(["Pick", "Place"]),
                  st.sampled_from(["a", "b"]), st.booleans())
_TREE = st.recursive(_LEAF, lambda inner: st.tuples(
    st.sampled_from(["Sequence", "ReactiveSequence", "Fallback", "Inverter"]), st.lists(inner, min_size=1, max_size=3)),
    max_leaves=10)


@settings(max_examples=300, deadline=None)
@given(_TREE)
def test_the_decoder_and_the_finished_tree_agree_on_what_ran_before(tree):
    """previous_sibling on the text written so far and handover.ran_before on the finished tree name
    the same leaf for every leaf under a sequence, self-closing or written as a pair."""
    from toolkit.handover import ran_before
    from toolkit.tree.xmlsafe import parse_xml

    out, leaves = [HEAD + "<Sequence>"], []
    write_drawn_tree(tree, out, leaves)
    text = "".join(out) + "</Sequence></BehaviorTree></root>"
    document = parse_xml(text)
    before_of = ran_before(document, lambda e: e.tag, list)
    found = [e for e in document.iter() if e.tag in ("Pick", "Place")]
    assert len(found) == len(leaves)
    for element, (offset, name, value) in zip(found, leaves):
        if element.getparent().tag not in SEQUENCES:
            continue
        entry = before_of.get(id(element))
        expected = None if entry is None else (entry[1].tag, [("object", entry[1].get("object"))])
        sibling = previous_sibling(text[:offset])
        assert (None if sibling is None else sibling[1:]) == expected, text[:offset]


#: a world with one door, and a dock the robot goes to without a port
DOOR_ACTIONS = ACTIONS + [ActionSpec("GoToDock"), ActionSpec("OpenDoor", ports=[
    PortSpec("door", type="door", required=True, values=["door_a"])])]


def test_in_a_repair_a_leaf_whose_tag_fixes_every_port_is_refused_at_its_tag():
    """``GoToDock`` (no ports) and ``OpenDoor`` where the world has one door: once the tag is
    written the copy is certain, so in a repair the tag's tokens are refused, and only those. A
    new tree keeps the value rule alone."""
    new, repair = repeat_policy(DOOR_ACTIONS), repeat_policy(DOOR_ACTIONS, repair=True)
    assert new.fixed == {} and repair.fixed == {"GoToDock": {}, "OpenDoor": {"door": "door_a"}}
    after_dock = HEAD + "<Sequence><GoToDock/>\n<"
    assert refused(after_dock, repair) == {"Go", "GoTo", "GoToDock"}
    assert refused(after_dock + "GoTo", repair) == {"Dock", "Dock/>"}
    assert refused(HEAD + '<Sequence><OpenDoor door="door_a"/><', repair) == {"Open", "OpenDoor"}
    assert refused(after_dock, new) == refused(after_dock, VALUES) == set()
    # a leaf whose ports can differ is left to the value rule
    assert refused(HEAD + '<Sequence><MoveTo location="dock"/><', repair) == set()


def test_in_a_repair_a_fallback_may_not_say_its_previous_child_again():
    """A new tree's fallback may retry a leaf; a repair's may not (the leaf has just failed)."""
    new, repair = repeat_policy(DOOR_ACTIONS), repeat_policy(DOOR_ACTIONS, repair=True)
    jammed = HEAD + '<Fallback><OpenDoor door="door_a"/><'
    assert refused(jammed, new) == set()
    assert refused(jammed, repair) == {"Open", "OpenDoor"}
    blocked = HEAD + '<ReactiveFallback><MoveTo location="hall_west"/><MoveTo location="'
    assert refused(blocked, new) == set()
    assert refused(blocked, repair) == {"hall_west"}
    tree = HEAD + '<Fallback><OpenDoor door="door_a"/><OpenDoor door="door_a"/></Fallback></BehaviorTree></root>'
    assert find_repeats(tree, new) == []
    assert find_repeats(tree, repair) == ['<OpenDoor door="door_a"/> repeats its previous sibling']
    docks = HEAD + "<Sequence><GoToDock/><GoToDock/></Sequence></BehaviorTree></root>"
    assert find_repeats(docks, new) == []
    assert find_repeats(docks, repair) == ["<GoToDock/> repeats its previous sibling"]


def test_find_repeats_names_what_the_guard_refuses():
    tree = HEAD + ('<Sequence><MoveTo location="dock"/><MoveTo location="dock"/><Stack object="red_small" '
                   'on="red_small"/><Wait wait_duration="1"/><Wait wait_duration="1"/></Sequence>'
                   '</BehaviorTree></root>')
    assert find_repeats(tree, VALUES) == ['<MoveTo location="dock"/> repeats its previous sibling',
                                          "Stack names red_small twice (on)"]
    retry = HEAD + '<Fallback><MoveTo location="dock"/><MoveTo location="dock"/></Fallback></BehaviorTree></root>'
    assert find_repeats(retry, VALUES) == []


@settings(max_examples=200, deadline=None)
@given(values=st.sets(st.text("abc_", min_size=1, max_size=5), min_size=2, max_size=6),
       data=st.data())
def test_typing_through_the_guard_never_ends_on_a_refused_value_nor_gets_stuck(values, data):
    """Walk a value token by token, each time among the tokens the grammar allows (the text so far
    leads to a value, or runs past its closing quote) less the ones the guard refuses: the walk
    never gets stuck and never ends on the previous sibling's value."""
    values = sorted(values)
    previous = data.draw(st.sampled_from(values))
    pieces = {v[i:j] for v in values for i in range(len(v)) for j in range(i + 1, len(v) + 1)}
    texts = sorted(pieces | {p + '"' for p in pieces} | {'"', '"/>'})
    guard = RepeatGuard(texts)
    ports = {"Go": {"to": frozenset(values)}}
    text = HEAD + f'<Sequence><Go to="{previous}"/><Go to="'
    typed = ""
    while '"' not in typed:
        rule = guard.rule(text + typed, ports)
        no = set() if rule is None else {texts[i] for i in rule[1]}
        allowed = [t for t in texts if t not in no and any(
            v.startswith(typed + t) or (typed + t).startswith(v + '"') for v in values)]
        assert allowed, (typed, previous)
        typed += data.draw(st.sampled_from(allowed))
    assert typed[:typed.index('"')] != previous


@settings(max_examples=200, deadline=None)
@given(names=st.sets(st.text("abc", min_size=1, max_size=4), min_size=2, max_size=6), data=st.data())
def test_typing_a_tag_through_the_guard_never_writes_the_refused_one_nor_gets_stuck(names, data):
    """The same walk over a tag name in a repair: after a leaf without ports, the next tag (among
    names that may be prefixes of one another) is never that leaf's, and some token is always left."""
    names = sorted(names)
    previous = data.draw(st.sampled_from(names))
    pieces = {n[i:j] for n in names for i in range(len(n)) for j in range(i + 1, len(n) + 1)}
    texts = sorted(pieces | {p + end for p in pieces for end in (" ", "/", ">")} | {" ", "/", ">"})
    guard = RepeatGuard(texts)
    policy = repeat_policy([ActionSpec(n) for n in names], repair=True)
    text = HEAD + f"<Sequence><{previous}/><"
    typed = ""
    while not any(end in typed for end in " />"):
        rule = guard.rule(text + typed, policy)
        no = set() if rule is None else {texts[i] for i in rule[1]}
        allowed = [t for t in texts if t not in no and any(
            n.startswith(typed + t) or any((typed + t) == n + end for end in " />") for n in names)]
        assert allowed, (typed, previous)
        typed += data.draw(st.sampled_from(allowed))
    assert typed[:-1] != previous


def test_an_adversarial_walk_with_the_real_tokenizer_cannot_repeat():
    """With the embedded model's tokenizer and the benchmark grammar: after ``MoveTo hall_east_end``
    and ``Pick red_large`` / ``Stack red_large on=``, a walk that always takes the token reaching
    furthest into the refused value (among those the grammar and the guard allow) still writes
    another value, and the document it closes validates."""
    import torch
    import xgrammar as xgr

    from toolkit.generators import request_for_task
    from toolkit.model.cache import ensure_embedded
    from toolkit.model.grammar import compile_ebnf
    from toolkit.model.load import load_tokenizer
    from toolkit.sim.task import load_task

    tokenizer = load_tokenizer(str(ensure_embedded()), True)
    texts = [tokenizer.decode([i]) for i in range(49152)]
    guard = RepeatGuard(texts)
    info = xgr.TokenizerInfo.from_huggingface(tokenizer, vocab_size=49152, stop_token_ids=[tokenizer.eos_token_id])
    compiler = xgr.GrammarCompiler(info)
    cases = (("nav-easy-05", '<Sequence><MoveTo location="hall_west"/><MoveTo location="hall_east_end"/>'
                             '<MoveTo location="', "hall_east_end"),
             ("manip-medium-01", '<Sequence><Pick object="red_large"/><Stack object="red_large" on="', "red_large"))
    for task_id, body, repeat in cases:
        actions = request_for_task(load_task(task_id)).actions
        values = port_values(actions)
        matcher = xgr.GrammarMatcher(compiler.compile_grammar(compile_ebnf(actions)), terminate_without_stop_token=True)
        text = HEAD + body
        assert matcher.accept_string(text)
        bitmask = xgr.allocate_token_bitmask(1, 49152)
        typed = ""
        while '"' not in typed:
            matcher.fill_next_token_bitmask(bitmask)
            bits = (bitmask[0].unsqueeze(1) >> torch.arange(32, dtype=torch.int32)) & 1
            choices = torch.nonzero(bits.flatten()[:49152]).flatten().tolist()
            rule = guard.rule(text + typed, values)
            no = set(rule[1]) if rule else set()
            choices = [t for t in choices if t not in no]
            assert choices, (task_id, typed)
            token = max(choices, key=lambda t: (len(os.path.commonprefix([typed + texts[t], repeat + '"'])), -t))
            assert matcher.accept_token(token)
            typed += texts[token]
        assert typed[:typed.index('"')] != repeat, (task_id, typed)


SETUPS = {"Place": {"Pick": ("object",)}, "Stack": {"Pick": ("object",)}}
HELD_ACTIONS = [ActionSpec("Pick", ports=[PortSpec("object", type="object", required=True, values=list(CUBES))]),
                ActionSpec("Place", ports=[PortSpec("object", type="object", required=True, values=list(CUBES)),
                                           PortSpec("target", type="place", required=True, values=["bin_red"])]),
                ActionSpec("Stack", ports=[PortSpec("object", type="object", required=True,
                                                    values=["red_small", "green_medium"]),
                                           PortSpec("on", type="object", required=True, values=["red_large"])])]


def test_a_step_right_after_its_set_up_takes_the_held_value():
    """After ``Pick red_small`` in a sequence, ``Place`` and ``Stack`` are of red_small; under a
    Fallback, after a pointer, or without the palette's set-up pairs nothing is refused."""
    policy = repeat_policy(HELD_ACTIONS, setups=SETUPS)
    text = HEAD + '<Sequence><Pick object="red_small"/><Place object="'
    assert refused(text, policy) == {"red_large", "green_medium"}
    assert refused(text, repeat_policy(HELD_ACTIONS)) == set()
    assert refused(HEAD + '<Fallback><Pick object="red_small"/><Place object="', policy) == set()
    assert refused(HEAD + '<Sequence><Pick object="{cube}"/><Place object="', policy) == set()
    assert refused(text, repeat_policy(HELD_ACTIONS, repair=True, setups=SETUPS)) == set()   # repairs keep every value


def test_a_step_that_cannot_take_the_held_value_is_refused_at_its_tag():
    """Stack offers red_small and green_medium only (the stated stacking): right after ``Pick
    red_large`` its tag is refused, while Place stays; after ``Pick red_small`` both stay."""
    policy = repeat_policy(HELD_ACTIONS, setups=SETUPS)
    texts = ["Stack", "St", "ack", "Place", "Pl", "Pick", "P", "Sequence", "S"]

    def refused_tags(text: str) -> set[str]:
        rule = RepeatGuard(texts).rule(text, policy)
        return set() if rule is None else {texts[i] for i in rule[1]}

    assert refused_tags(HEAD + '<Sequence><Pick object="red_large"/><') == {"Stack", "St", "Pick"}
    assert refused_tags(HEAD + '<Sequence><Pick object="red_large"/><St') == {"ack"}
    assert refused_tags(HEAD + '<Sequence><Pick object="red_small"/><') == {"Pick"}  # the gripper is full
    assert not policy.fits(HEAD + '<Sequence><Pick object="red_large"/>', "Stack")
    assert policy.fits(HEAD + '<Sequence><Pick object="red_large"/>', "Place")
    assert policy.fits(HEAD + '<Sequence><Pick object="red_small"/>', "Stack")
    doc = HEAD + '<Sequence><Pick object="red_small"/><Place object="green_medium" target="bin_red"/></Sequence>'
    assert find_repeats(doc + "</BehaviorTree></root>", policy) == [
        '<Place object="green_medium" target="bin_red"/> does not take object="red_small" from the Pick before it']


def test_a_step_that_holds_something_does_not_follow_itself_in_a_sequence():
    """Regression (manip-medium-04, zero-shot): ``Pick yellow_large`` then ``Pick green_medium``, the
    base still in the gripper. Right after a Pick in a sequence another Pick is refused at its tag;
    under a Fallback (a retry), in a repair, after a step that holds nothing, or without the
    palette's set-up pairs it stays. A set-up sharing no port (``MoveTo`` before ``OpenDoor``)
    holds nothing: waypoints follow each other."""
    policy = repeat_policy(HELD_ACTIONS, setups=SETUPS)
    texts = ["Pick", "Pi", "ck", "P", "Place", "Stack", "Sequence"]

    def refused_tags(text: str, which=policy) -> set[str]:
        rule = RepeatGuard(texts).rule(text, which)
        return set() if rule is None else {texts[i] for i in rule[1]}

    assert policy.holds("Pick") and not policy.holds("Place")
    assert refused_tags(HEAD + '<Sequence><Pick object="{cube}"/><') == {"Pick", "Pi"}
    assert refused_tags(HEAD + '<Sequence><Pick object="red_small"/><Pi') == {"ck"}
    assert refused_tags(HEAD + '<Fallback><Pick object="red_small"/><') == set()
    assert refused_tags(HEAD + '<Sequence><Pick object="red_small"/><', repeat_policy(HELD_ACTIONS)) == set()
    assert refused_tags(HEAD + '<Sequence><Pick object="red_small"/><',
                        repeat_policy(HELD_ACTIONS, repair=True, setups=SETUPS)) == set()
    placed = HEAD + '<Sequence><Pick object="red_small"/><Place object="red_small" target="bin_red"/><'
    assert "Pick" not in refused_tags(placed)  # the gripper is empty again
    assert not policy.fits(HEAD + '<Sequence><Pick object="red_small"/>', "Pick")
    assert policy.fits(HEAD + '<Sequence><Pick object="red_small"/>', "Place")
    doors = repeat_policy([ActionSpec("MoveTo", ports=[PortSpec("location", type="location", values=["a", "b"])]),
                           ActionSpec("OpenDoor")], setups={"OpenDoor": {"MoveTo": ()}})
    assert not doors.holds("MoveTo") and doors.fits(HEAD + '<Sequence><MoveTo location="a"/>', "MoveTo")
    doc = HEAD + '<Sequence><Pick object="yellow_large"/><Pick object="green_medium"/></Sequence></BehaviorTree></root>'
    assert find_repeats(doc, policy) == [
        '<Pick object="green_medium"/> comes right after <Pick object="yellow_large"/>, '
        "while what that one took is still held"]


def test_a_step_that_takes_the_held_value_does_not_follow_one_that_took_it():
    """Regression (manip-medium-04, zero-shot, once Pick after Pick was refused): ``Place
    green_medium`` then ``Stack red_small on green_medium``, red never picked. Right after a Place
    or Stack in a sequence, Place and Stack are refused at their tags (the gripper is empty) and
    Pick stays; under a Fallback the second is an alternative and stays."""
    policy = repeat_policy(HELD_ACTIONS, setups=SETUPS)
    texts = ["Pick", "Place", "Pl", "Stack", "St", "P", "Sequence"]

    def refused_tags(text: str) -> set[str]:
        rule = RepeatGuard(texts).rule(text, policy)
        return set() if rule is None else {texts[i] for i in rule[1]}

    assert policy.takes("Place") == {"Pick"} and policy.takes("Pick") == frozenset()
    placed = '<Pick object="red_small"/><Place object="red_small" target="bin_red"/><'
    assert refused_tags(HEAD + "<Sequence>" + placed) == {"Place", "Pl", "Stack", "St"}
    stacked = '<Pick object="red_small"/><Stack object="red_small" on="red_large"/><'
    assert refused_tags(HEAD + "<Sequence>" + stacked) == {"Place", "Pl", "Stack", "St"}
    assert refused_tags(HEAD + '<Fallback><Place object="red_small" target="bin_red"/><') == set()
    assert policy.fits(HEAD + "<Sequence>" + placed[:-1], "Pick")
    assert not policy.fits(HEAD + "<Sequence>" + placed[:-1], "Stack")
    doc = HEAD + ('<Sequence><Pick object="green_medium"/><Place object="green_medium" target="bin_red"/>'
                  '<Stack object="red_small" on="green_medium"/></Sequence></BehaviorTree></root>')
    assert find_repeats(doc, policy) == [
        '<Stack object="red_small" on="green_medium"/> comes right after '
        '<Place object="green_medium" target="bin_red"/>, which left nothing held']
