"""The copy bias (toolkit.model.copying): the example's skeleton, where an unfinished answer stands
in it, and which tokens write what the example has next there."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from toolkit.model.copying import CLOSE, CopyBias, Skeleton, next_in_example, skeleton
from toolkit.model.cover import CoverGuard
from toolkit.model.grammar import between_elements

EXAMPLE = ('<root BTCPP_format="4">\n  <BehaviorTree ID="MainTree">\n    <Sequence>\n'
           '      <MoveTo location="loading"/>\n      <IfThenElse>\n'
           '        <IsObjectAt object="box_3" location="loading"/>\n        <MoveTo location="packing"/>\n'
           '        <GoToDock/>\n      </IfThenElse>\n    </Sequence>\n  </BehaviorTree>\n</root>\n')
HEAD = '<root BTCPP_format="4">\n  <BehaviorTree ID="MainTree">\n'
TOKENS = ["<", "<If", "<IfThenElse", "If", "Then", "Else", ">", "<Fallback", "<Move", "To", " location",
          '="', "loading", "packing", '"/>', "\n", "      ", "\n      <", "<Go", "GoTo", "Dock", " </", "</", "/",
          "Fall", "back", "\n      <If"]


def bias():
    return CopyBias(CoverGuard(TOKENS))


def texts(ids):
    return {TOKENS[i] for i in ids}


def test_the_skeleton_is_the_main_trees_element_names():
    found = skeleton(EXAMPLE)
    assert found == Skeleton("Sequence", (Skeleton("MoveTo"), Skeleton("IfThenElse", (
        Skeleton("IsObjectAt"), Skeleton("MoveTo"), Skeleton("GoToDock")))))
    two = ('<root BTCPP_format="4" main_tree_to_execute="B"><BehaviorTree ID="A"><Wait/></BehaviorTree>'
           '<BehaviorTree ID="B"><Fallback><Dock/><Wait/></Fallback></BehaviorTree></root>')
    assert skeleton(two) == Skeleton("Fallback", (Skeleton("Dock"), Skeleton("Wait")))
    assert skeleton("<root><BehaviorTree ID='x'>") is None
    assert skeleton("not xml") is None


def test_the_next_element_follows_the_answer_down_the_example():
    example = skeleton(EXAMPLE)
    assert next_in_example(HEAD + "    ", example) == "Sequence"
    text = HEAD + '    <Sequence>\n      <MoveTo location="loading"/>\n      '
    assert next_in_example(text, example) == "IfThenElse"
    assert next_in_example(text + "<", example) == "IfThenElse"
    assert next_in_example(text + "<If", example) == "IfThenElse"
    inside = text + '<IfThenElse>\n        <IsObjectAt object="box_3" location="loading"/>\n        '
    assert next_in_example(inside, example) == "MoveTo"
    done = inside + '<MoveTo location="packing"/>\n        <GoToDock/>\n      '
    assert next_in_example(done, example) == CLOSE
    assert next_in_example(done + "</IfThenElse>\n    ", example) == CLOSE   # the top sequence has two children


def test_an_answer_that_left_the_examples_shape_gets_no_bias():
    example = skeleton(EXAMPLE)
    text = HEAD + '    <Sequence>\n      <MoveTo location="loading"/>\n      <Fallback>\n        '
    assert next_in_example(text, example) is None
    assert bias().boosted(text, example) == []
    more = HEAD + '    <Sequence>\n      <MoveTo location="a"/>\n      <MoveTo location="b"/>\n      <Wait>\n'
    assert next_in_example(more, example) is None          # a third child where the example has two
    assert next_in_example(HEAD + '    <Sequence>\n      <MoveTo location="', example) is None   # inside a value
    assert bias().boosted(HEAD, None) == []


def test_the_tokens_that_write_the_wanted_element():
    example = skeleton(EXAMPLE)
    text = HEAD + '    <Sequence>\n      <MoveTo location="loading"/>'
    assert texts(bias().boosted(text, example)) == {"<", "<If", "<IfThenElse", "\n      <", "\n      <If"}
    assert texts(bias().boosted(text + "\n      <", example)) == {"If"}
    assert texts(bias().boosted(text + "\n      <If", example)) == {"Then"}
    closing = HEAD + '    <Sequence>\n      <MoveTo location="a"/>\n      <IfThenElse><A/><B/><C/></IfThenElse>\n    '
    # where the example has no more children, the answer decides (closings are never favoured)
    assert next_in_example(closing, example) == CLOSE
    assert bias().boosted(closing, example) == [] and bias().boosted(closing + "<", example) == []


@settings(max_examples=60, deadline=None)
@given(st.integers(min_value=len(HEAD), max_value=len(EXAMPLE) - 1))
def test_writing_the_example_itself_it_asks_for_the_examples_own_next_element(cut):
    """Between two elements of the example's own text, what it asks for is what the text has next."""
    import re

    text = EXAMPLE[:cut]
    wanted = next_in_example(text, skeleton(EXAMPLE))
    after = re.match(r"\s*<(/?)([A-Za-z_][A-Za-z0-9_]*)?", EXAMPLE[cut:])
    if between_elements(text) and "</BehaviorTree>" not in text:
        assert wanted == (CLOSE if after.group(1) else after.group(2))
