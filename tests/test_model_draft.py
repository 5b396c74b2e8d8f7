"""Drafts for speculative decoding (toolkit.model.drafts): n-gram tables of training trees and prompt lookup."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from toolkit.model.drafts import LONGEST, NgramDrafts, drafts_for_corpus, hint_draft, lookup_draft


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


def test_the_table_keeps_the_most_frequent_continuation_seen_at_least_twice():
    drafts = NgramDrafts.from_sequences([[1, 2, 3, 4], [1, 2, 3, 5], [1, 2, 3, 4], [7, 8, 9]])
    assert drafts.table[(2, 3)] == 4 and drafts.table[(1, 2, 3)] == 4
    assert (7, 8) not in drafts.table  # 9 followed it once only
    assert drafts.continue_([0, 1, 2], 5) == [3, 4]  # (3, 4) was never followed by anything
    assert drafts.continue_([7, 8], 5) == []


def test_proposals_fall_back_to_prompt_lookup():
    drafts = NgramDrafts.from_sequences([[1, 2, 3], [1, 2, 3]])
    assert drafts.propose([5, 1, 2], 2) == [3]
    assert drafts.propose([5, 6, 9, 5, 6], 2) == [9, 5]  # unknown to the table: the context's own repeat


def test_the_table_survives_json():
    drafts = NgramDrafts.from_sequences([[4, 5, 6, 7, 8]] * 2)
    again = NgramDrafts.from_json(drafts.to_json())
    assert again.table == drafts.table and again.continue_([4, 5], 3) == [6, 7, 8]


@settings(max_examples=100, deadline=None)
@given(st.permutations(list(range(30))), st.integers(2, 28), st.integers(1, 8))
def test_a_memorised_tree_is_drafted_as_it_goes_on(sequence, cut, size):
    drafts = NgramDrafts.from_sequences([sequence, sequence])
    assert drafts.continue_(sequence[:cut], size) == sequence[cut:cut + size]
    assert len(max(drafts.table, key=len)) == LONGEST


def test_corpus_drafts_are_built_once_and_cached(tmp_path, monkeypatch):
    """The tokenizer comes from the shared model cache before ``BTGEN_CACHE`` moves the drafts'
    cache into ``tmp_path`` (moved first, the test converted the whole model again: 57 s). A
    partial file another process is writing (its name carries that process's id) is left alone."""
    import json

    from transformers import AutoTokenizer

    from toolkit.model.cache import ensure_embedded

    tokenizer = AutoTokenizer.from_pretrained(str(ensure_embedded()))
    monkeypatch.setenv("BTGEN_CACHE", str(tmp_path / "cache"))
    tree = '<root BTCPP_format="4">\n  <BehaviorTree ID="MainTree">\n    <MoveTo location="dock"/>\n  </BehaviorTree>\n</root>'
    corpus = tmp_path / "train.jsonl"
    corpus.write_text("".join(json.dumps({"instruction": "i", "input": "x", "output": tree}) + "\n" for _ in range(2)))
    (tmp_path / "cache" / "drafts").mkdir(parents=True)
    other = tmp_path / "cache" / "drafts" / "partial-of-another-process.1.tmp"
    other.write_text("{")
    drafts = drafts_for_corpus(corpus, tokenizer)
    assert other.read_text() == "{"
    ids = tokenizer(tree, add_special_tokens=False)["input_ids"]
    assert drafts.continue_(ids[:4], 3) == ids[4:7]
    cached = list((tmp_path / "cache" / "drafts").glob("*.json"))
    assert len(cached) == 1
    cached[0].write_text(cached[0].read_text().replace(f"[[{ids[2]}, {ids[3]}], {ids[4]}]", "[[1, 2], 3]"))
    assert drafts_for_corpus(corpus, tokenizer).table.get((1, 2)) == 3  # read back, not rebuilt
    assert drafts_for_corpus(tmp_path, tokenizer) is None


def test_an_earlier_answer_drafts_what_followed_the_row_tail_in_it():
    old = [10, 11, 12, 13, 14, 15, 16]
    # the new answer reached (12, 13) again, after a leaf the old one did not have: go on as the old one did
    assert hint_draft(old, [1, 2, 99, 12, 13], 3) == [14, 15, 16]
    assert hint_draft(old, [1, 2, 99, 12, 13], 8) == [14, 15, 16]
    # a single shared token is too little to trust, and the old answer's end has nothing after it
    assert hint_draft(old, [99, 13], 3) == []
    assert hint_draft(old, [15, 16], 3) == []
    assert hint_draft([], [1, 2], 3) == []


@settings(max_examples=50, deadline=None)
@given(old=st.lists(st.integers(0, 6), min_size=3, max_size=30), cut=st.integers(2, 29), size=st.integers(1, 8))
def test_a_hint_draft_is_what_followed_a_copy_of_the_tail(old, cut, size):
    cut = min(cut, len(old) - 1)
    found = hint_draft(old, [50] + old[:cut], size)
    assert found, "the row's own tail occurs in the old answer"
    # the draft is a stretch of the old answer right after an occurrence of the row's last two tokens
    starts = [s for s in range(len(old) - 1) if old[s:s + 2] == old[cut - 2:cut] and old[s + 2:s + 2 + size] == found]
    assert starts and len(found) <= size
