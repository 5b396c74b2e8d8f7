"""Prompt-lookup drafts (toolkit.model.decode.lookup_draft): what speculative decoding offers the model."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from toolkit.model.decode import lookup_draft


def test_the_latest_occurrence_of_the_longest_tail_is_continued():
    #        0  1  2  3  4  5  6  7  8  9
    context = [5, 6, 7, 1, 5, 6, 8, 9, 5, 6]
    # tail (5, 6) last occurred at 4, followed by 8, 9, 5, 6
    assert lookup_draft(context, 3) == [8, 9, 5]
    # a 3-token tail (9, 5, 6) never occurred before: the 2-token one answers
    assert lookup_draft(context, 8, longest=3) == [8, 9, 5, 6]


def test_no_draft_without_an_earlier_occurrence():
    assert lookup_draft([1, 2, 3, 4], 5) == []
    assert lookup_draft([], 5) == []
    assert lookup_draft([7], 5) == []


def test_a_longer_match_wins_over_a_later_shorter_one():
    # (2, 3) occurs at 0 followed by 4; the later single 3 at 5 is followed by 9
    context = [2, 3, 4, 0, 0, 3, 9, 2, 3]
    assert lookup_draft(context, 1) == [4]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 5), max_size=40), st.integers(1, 10), st.integers(1, 4))
def test_a_draft_continues_an_earlier_occurrence_of_the_tail(context, size, longest):
    draft = lookup_draft(context, size, longest)
    assert len(draft) <= size
    if not draft:
        # no earlier occurrence of even the last token (other than itself)
        assert not context or context[-1] not in context[:-1]
        return
    end = len(context)
    found = False
    for n in range(1, longest + 1):
        tail = context[end - n:]
        for start in range(0, end - n):
            if context[start:start + n] == tail and context[start + n:start + n + size] == draft:
                found = True
    assert found
