"""Stated attempt counts (toolkit.generators.attempts): the reader, the steps a count is about, the
places a retry can open (toolkit.model.placement.retry_points) and the count the grammar then
offers."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from hypothesis import given, strategies as st

from toolkit.generators import request_for_task
from toolkit.generators.attempts import retries_something, retry_targets, stated_attempts
from toolkit.generators.prompt import parse_alpaca_input
from toolkit.model.placement import retry_points
from toolkit.sim.task import load_task

WORDS = {2: "two", 3: "three", 4: "four", 5: "five", 6: "six"}


@pytest.mark.parametrize("text, counts", [
    ("when a grasp slips, try again, up to three times per cube", (3,)),
    ("look for the blue cube up to three times before you decide it's gone", (3,)),
    ("Then make up to 2 attempts to open the door", (2,)),
    ("move goal; if it fails, try again, 5 attempts at most", (5,)),
    ("no more than four goes at the door, then up to 2 tries at the window", (4, 2)),
    ("Up to 10 tries, and up to ten tries again", (10,)),
    ("plan again, at most twice", ()),           # as often a recovery round's count
    ("repeat this three times: move, then wait", ()),   # a repetition, not a retry
    ("walk the patrol three times in a row", ()),
    ("up to one attempt", ()),                   # one attempt is no retry
    ("box 3 is on shelf 2", ()),
])
def test_attempt_counts_are_read_where_tries_are_counted(text, counts):
    assert stated_attempts(text) == counts


@given(count=st.integers(2, 99), spelled=st.booleans(), noun=st.sampled_from(["times", "attempts", "tries", "goes"]),
       before=st.sampled_from(["", "Pick the cube; ", "if it slips, "]))
def test_any_count_of_tries_is_read_and_a_bare_count_of_times_is_not(count, spelled, noun, before):
    number = WORDS.get(count, str(count)) if spelled else str(count)
    assert stated_attempts(f"{before}try it up to {number} {noun}.") == (count,)
    assert stated_attempts(f"{before}do it {number} times.") == ()


@pytest.mark.parametrize("task, expected", [
    ("manip-hard-01", {"Pick"}), ("manip-hard-02", {"Pick"}), ("manip-hard-03", {"IsObjectVisible"}),
    ("manip-hard-05", {"Pick"}), ("nav-hard-06", {"DetectObject"}),
    ("nav-hard-01", set()),                      # "at most twice": no count read
])
def test_a_count_is_about_the_step_its_sentence_speaks_of(task, expected):
    """The benchmark tasks that state a count: the reference tree retries exactly the step whose
    palette description shares the most words with the count's sentence ("look" and DetectObject's
    "Look for an object", "a grasp slips" and Pick's "grasp it ... slips")."""
    request = request_for_task(load_task(task))
    assert retry_targets(request.description, request.actions) == expected
    reference = load_task(task).reference_path().read_text(encoding="utf-8")
    wrapped = set(re.findall(r'<RetryUntilSuccessful num_attempts="\d+">\s*<(\w+)', reference))
    assert wrapped == expected


def test_a_count_whose_sentence_shares_no_word_leaves_every_step_to_the_model():
    from toolkit.generators import ActionSpec

    actions = [ActionSpec("MoveTo", description="Drive to a named place."),
               ActionSpec("IsDoorOpen", "condition", description="SUCCESS when the door is open."),
               ActionSpec("Fallback", "control")]
    assert retry_targets("Up to three times.", actions) == {"MoveTo", "IsDoorOpen"}
    assert retry_targets("Drive to the kitchen.", actions) == set()


def test_every_benchmark_task_stating_a_count_retries_with_it_in_its_reference():
    found = {}
    for path in sorted(Path("specs/tasks").glob("*.yaml")):
        task = load_task(path.stem)
        counts = stated_attempts(task.description)
        if counts:
            reference = task.reference_path().read_text(encoding="utf-8")
            found[task.id] = set(map(int, re.findall(r'RetryUntilSuccessful num_attempts="(\d+)"', reference)))
            assert found[task.id] == set(counts), task.id
    assert sorted(found) == ["manip-hard-01", "manip-hard-02", "manip-hard-03", "manip-hard-05", "nav-hard-06"]


def test_the_training_split_counts_the_readme_gives():
    """README "A stated attempt count gets its retry": of the training records whose description
    states a count, all but one retry something, and every RetryUntilSuccessful among them takes a
    stated count."""
    stated = retrying = with_retry_decorator = all_stated = 0
    for line in Path("datasets/btgen-synth/train.jsonl").read_text(encoding="utf-8").splitlines():
        record = json.loads(line)
        counts = stated_attempts(parse_alpaca_input(record["input"])[0])
        if not counts:
            continue
        stated += 1
        retrying += retries_something(record["output"])
        numbers = [int(n) for n in re.findall(r'RetryUntilSuccessful num_attempts="(\d+)"', record["output"])]
        if numbers:
            with_retry_decorator += 1
            all_stated += all(n in counts for n in numbers)
    assert (stated, retrying, with_retry_decorator, all_stated) == (1667, 1666, 1642, 1642)


NAV_HARD_06 = """<root BTCPP_format="4">
  <BehaviorTree ID="MainTree">
    <Sequence>
      <Fallback>
        <Sequence>
          <MoveTo location="shelf_c"/>
          <DetectObject object="box_2" location="{found}"/>
        </Sequence>
        <IsObjectAt object="box_2" location="shelf_d"></IsObjectAt>
      </Fallback>
      <DetectObject object="box_2" location="{found}"/>
    </Sequence>
  </BehaviorTree>
</root>"""


def test_a_retry_can_open_before_each_self_closing_leaf_it_is_about():
    points = retry_points(NAV_HARD_06, {"DetectObject", "IsObjectAt"}, 3)
    assert [NAV_HARD_06[p.cut:].split("\n", 2)[1].strip()[:13] for p in points] == ["<DetectObject"] * 2
    for point in points:
        assert point.continuation.startswith("\n" + " " * (len(point.continuation) - len(point.continuation.lstrip("\n ")) - 1))
        opening, leaf = point.continuation.strip("\n").split("\n")
        assert opening.strip() == '<RetryUntilSuccessful num_attempts="3">'
        assert leaf == opening[:len(opening) - len(opening.lstrip())] + "  <DetectObject"
        assert NAV_HARD_06[:point.cut].endswith(">")
    assert retry_points(NAV_HARD_06, {"MoveTo"}, 2)[0].continuation.endswith("  <MoveTo")
    assert retry_points(NAV_HARD_06, {"GoToDock"}, 3) == []
    assert not retries_something(NAV_HARD_06)
    assert retries_something(NAV_HARD_06.replace("<Fallback>", '<RecoveryNode number_of_retries="2">'))

