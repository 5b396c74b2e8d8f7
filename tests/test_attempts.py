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
    ("repeat the look up to three times", (3,)),   # a retry in the training data
    ("plan again, at most twice", ()),           # as often a recovery round's count
    ("plan again, at most 3 times", ()),
    ("repeat this three times: move, then wait", ()),   # a repetition, not a retry
    ("walk the patrol three times in a row", ()),
    ("up to 1 attempts", ()), ("0 tries", ()),   # one attempt is no retry
    ("box 3 is on shelf 2", ()),
    # the end of a longer number or of a range, and multipliers, are no count
    ("twenty-five attempts", ()), ("up to twenty five attempts", ()), ("up to 1,500 attempts", ()),
    ("2.5 attempts", ()), ("try 3-4 attempts", ()), ("up to 2 or 3 attempts", ()),
    ("between 2 and 4 attempts", ()), ("drive up to 5 times faster", ()), ("wait up to 3 times as long", ()),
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
    targets = retry_targets(request.description, request.actions)
    assert set(targets) == expected and set(targets.values()) <= {3}
    reference = load_task(task).reference_path().read_text(encoding="utf-8")
    wrapped = set(re.findall(r'<RetryUntilSuccessful num_attempts="\d+">\s*<(\w+)', reference))
    assert wrapped == expected


def test_each_count_goes_with_the_steps_its_own_sentence_speaks_of():
    """A sentence that shares no word with any step (its words all stop words or counts) leaves
    every offered leaf to the model; two counts in two sentences each go with their own steps,
    and word forms meet ("moving" and MoveTo's "move", "slipped" and Pick's "slips")."""
    from toolkit.generators import ActionSpec

    actions = [ActionSpec("MoveTo", description="Drive to a named place."),
               ActionSpec("IsDoorOpen", "condition", description="SUCCESS when the door is open."),
               ActionSpec("Pick", description="Grasp the object and lift it; FAILURE if it slips."),
               ActionSpec("Fallback", "control")]
    leaves = {"MoveTo", "IsDoorOpen", "Pick"}
    for said in ("Up to three times.", "Try it again up to 3 times.", "Go. Then up to 4 attempts."):
        targets = retry_targets(said, actions)
        assert set(targets) == leaves and len(set(targets.values())) == 1, said
    assert retry_targets("Drive to the kitchen.", actions) == {}
    assert retry_targets("If the grasp slipped, try it up to 3 times. When moving fails, up to 5 attempts.",
                         actions) == {"Pick": 3, "MoveTo": 5}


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
    """Before each self-closing DetectObject, at that leaf's own indentation, with the leaf one
    level deeper; not before a leaf written as a pair (IsObjectAt) or one no count is about."""
    points = retry_points(NAV_HARD_06, {"DetectObject": 3, "IsObjectAt": 3})
    lines = NAV_HARD_06.split("\n")
    looks = [line for line in lines if "<DetectObject" in line]
    assert len(points) == len(looks) == 2
    for point, look in zip(points, looks):
        indent = look[:len(look) - len(look.lstrip())]
        assert NAV_HARD_06[:point.cut].endswith(">") and NAV_HARD_06[point.cut:].startswith("\n" + look)
        assert point.continuation == f'\n{indent}<RetryUntilSuccessful num_attempts="3">\n{indent}  <DetectObject'
    assert retry_points(NAV_HARD_06, {"MoveTo": 2})[0].continuation.split("\n")[1].strip() == \
        '<RetryUntilSuccessful num_attempts="2">'
    assert retry_points(NAV_HARD_06, {"GoToDock": 3}) == []
    assert not retries_something(NAV_HARD_06)
    assert retries_something(NAV_HARD_06.replace("<Fallback>", '<RecoveryNode number_of_retries="2">'))

