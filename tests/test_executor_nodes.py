"""Unit tests of the executor's nodes, one group per node type, on the edge cases BT.CPP 4.10 and Nav2 document.

Each test ticks a small tree whose leaves follow outcome scripts (S, F, R, K)
and compares the rendered tick lines (``"2 RUNNING | a=S b:halt"``) with the
values read off BT.CPP's sources and gtests (``src/controls``,
``src/decorators``, ``tests/gtest_*.cpp``) or navigation2's
``nav2_behavior_tree/plugins``. Wherever BT.CPP itself can run the same tree
(``behaviortreepy``, BT.CPP 4.8.2), :func:`check` also asserts that BT.CPP
gives the very same lines, so the expected values are grounded in the real
library. An error line is compared only by its tick (``"1 EXC"``), since the
messages differ.

Not comparable with the oracle, and so checked against the sources only:
TryCatch (new in 4.10), the timer nodes (BT.CPP uses real time), Nav2's nodes,
skills, and the places where 4.10 changed behaviour since 4.8.2 (Switch's
strict number parsing, typed SubTree literals).

The SetBlackboard, typed-entry and SubTree-literal tests began as strict
xfails that pinned real disagreements with BT.CPP; they are now the
regression tests of those fixes.
"""

from __future__ import annotations

import math

import pytest

from toolkit.execute.build import build_tree_from_text
from toolkit.execute.errors import TreeBuildError
from toolkit.execute.oracle import available, run_scripted_btcpp
from toolkit.execute.scripted import ScriptBook
from toolkit.execute.skills import Skill, SkillRegistry
from toolkit.execute.status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS
from toolkit.execute.ticktest import run_scripted
from toolkit.palette import find_palette
from toolkit.tree.parse import parse_document

ORACLE = available()


# --------------------------------------------------------------------- helpers

def stubs(*names: str) -> str:
    """Scripted leaves ``<Stub name="a"/>...``."""
    return "".join(f'<Stub name="{name}"/>' for name in names)


def document(main: str, **subtrees: str) -> str:
    """A document whose main tree is ``main`` (and more BehaviorTrees by ID)."""
    trees = "".join(f'<BehaviorTree ID="{tree_id}">{body}</BehaviorTree>' for tree_id, body in subtrees.items())
    return (f'<root BTCPP_format="4" main_tree_to_execute="Main">'
            f'<BehaviorTree ID="Main">{main}</BehaviorTree>{trees}</root>')


def _text(tree: str) -> str:
    return tree if tree.lstrip().startswith("<root") else document(tree)


def _render(lines) -> list[str]:
    return [f"{line.tick} EXC" if line.error is not None else line.render() for line in lines]


def ours(tree: str, outcomes: dict, ticks: int = 6, mode: str = "exactly", period_ms: float = 0.0) -> list[str]:
    """Our executor's tick lines for ``tree`` (a main-tree body or a whole document)."""
    return _render(run_scripted(parse_document(_text(tree)), outcomes, ticks, mode, period_ms=period_ms))


def btcpp(tree: str, outcomes: dict, ticks: int = 6, mode: str = "exactly") -> list[str]:
    """BT.CPP's tick lines for the same tree."""
    return _render(run_scripted_btcpp(_text(tree), outcomes, ticks, mode))


def check(tree: str, outcomes: dict, expected: list[str], ticks: int = 6, mode: str = "exactly",
          oracle: bool = True, period_ms: float = 0.0) -> None:
    """Assert our lines, and (with ``oracle``) that BT.CPP gives the same ones."""
    assert ours(tree, outcomes, ticks, mode, period_ms) == expected
    if oracle and ORACLE:
        assert btcpp(tree, outcomes, ticks, mode) == expected, "BT.CPP disagrees with the expected lines"


def build(tree: str, outcomes: dict | None = None, **options):
    """An ExecTree over scripted leaves, and its ScriptBook (for the events)."""
    book = ScriptBook(outcomes or {"unused": "S"})
    return build_tree_from_text(_text(tree), stubs=book.stubs(), **options), book


ABC = stubs("a", "b", "c")
#: a main tree that counts ticks in ``cnt`` and re-ticks ``body`` reactively after the counter
COUNTED = ('<Sequence><Script code="cnt := 0"/><ReactiveSequence><Script code="cnt += 1"/>{}'
           '</ReactiveSequence></Sequence>')


def counted(body: str) -> str:
    return COUNTED.format(body)


# -------------------------------------------------------------------- Parallel

def parallel(success: str, failure: str, children: str = ABC) -> str:
    return f'<Parallel success_count="{success}" failure_count="{failure}">{children}</Parallel>'


def test_parallel_positive_success_threshold_halts_the_rest():
    """Parallel success_count=2: SUCCESS once two children succeeded; the running one is halted."""
    check(parallel("2", "1"), {"a": "RS", "b": "S", "c": "R"},
          ["1 RUNNING | a=R b=S c=R", "2 SUCCESS | a=S c:halt"])


def test_parallel_positive_failure_threshold():
    """Parallel failure_count=2: completed children are not re-ticked; FAILURE at the second failure."""
    check(parallel("1", "2"), {"a": "F", "b": "RF", "c": "R"},
          ["1 RUNNING | a=F b=R c=R", "2 FAILURE | b=F c:halt"])


def test_parallel_minus_one_means_all_children():
    """Parallel success_count=-1: every child must succeed."""
    check(parallel("-1", "1"), {"a": "S", "b": "RS", "c": "RRS"},
          ["1 RUNNING | a=S b=R c=R", "2 RUNNING | b=S c=R", "3 SUCCESS | c=S"])


def test_parallel_fails_as_soon_as_success_is_impossible():
    """Parallel -1/-1: one failure makes success_count=3 unreachable, so FAILURE before b and c are ticked."""
    check(parallel("-1", "-1"), {"a": "F", "b": "RF", "c": "RRF"}, ["1 FAILURE | a=F"])


def test_parallel_minus_two_is_all_but_one():
    """Parallel success_count=-2 of 3 children needs 2 successes; the check runs after each child."""
    check(parallel("-2", "1"), {"a": "S", "b": "S", "c": "R"}, ["1 SUCCESS | a=S b=S"])


@pytest.mark.parametrize("success, failure", [("4", "1"), ("1", "4"), ("-1", "5")])
def test_parallel_impossible_threshold_throws_at_tick(success, failure):
    """Parallel thresholds above the number of children throw at the first tick ('can never succeed/fail')."""
    check(parallel(success, failure), {"a": "S", "b": "S", "c": "R"}, ["1 EXC"])


def test_parallel_very_negative_threshold_clamps_to_zero():
    """Parallel success_count=-5 of 3 children clamps to 0: SUCCESS after the first child."""
    check(parallel("-5", "1"), {"a": "S", "b": "S", "c": "R"}, ["1 SUCCESS | a=S"])


def test_parallel_zero_success_threshold_halts_the_running_child():
    """Parallel success_count=0: SUCCESS right after the first child, which is halted."""
    check(parallel("0", "1"), {"a": "R", "b": "R", "c": "R"}, ["1 SUCCESS | a=R a:halt"])


def test_parallel_skipped_children_count_as_success_for_negative_threshold():
    """Parallel success_count=-1: skipped children count towards 'all', and are re-ticked every tick."""
    check(parallel("-1", "1"), {"a": "K", "b": "RS", "c": "S"},
          ["1 RUNNING | a=K b=R c=S", "2 SUCCESS | a=K b=S"])
    check(parallel("-1", "1"), {"a": "K", "b": "K", "c": "K"}, ["1 SUCCESS | a=K b=K c=K"])


def test_parallel_skipped_children_do_not_count_for_positive_threshold():
    """Parallel success_count=2 with a skipped child keeps running; all skipped -> SKIPPED."""
    check(parallel("2", "1"), {"a": "K", "b": "S", "c": "R"},
          ["1 RUNNING | a=K b=S c=R", "2 RUNNING | a=K c=R", "3 RUNNING | a=K c=R"], ticks=3)
    check(parallel("2", "1", stubs("a", "b")), {"a": "K", "b": "K"},
          ["1 SKIPPED | a=K b=K", "2 SKIPPED | a=K b=K"], ticks=2)


# ----------------------------------------------------------------- ParallelAll

def parallel_all(max_failures: str) -> str:
    return f'<ParallelAll max_failures="{max_failures}">{ABC}</ParallelAll>'


@pytest.mark.parametrize("max_failures, outcomes, last", [
    ("1", {"a": "F", "b": "RS", "c": "S"}, "2 FAILURE | b=S"),
    ("2", {"a": "F", "b": "RS", "c": "S"}, "2 SUCCESS | b=S"),
    ("2", {"a": "F", "b": "RF", "c": "S"}, "2 FAILURE | b=F"),
    ("-1", {"a": "F", "b": "RF", "c": "S"}, "2 SUCCESS | b=F"),
    ("-1", {"a": "F", "b": "RF", "c": "F"}, "2 FAILURE | b=F"),
])
def test_parallel_all_waits_for_every_child_then_counts_failures(max_failures, outcomes, last):
    """ParallelAll decides only when all children completed: FAILURE iff failures >= max_failures (-1 = all)."""
    first = f"1 RUNNING | a=F b=R c={outcomes['c']}"
    check(parallel_all(max_failures), outcomes, [first, last])


def test_parallel_all_impossible_max_failures_throws():
    """ParallelAll max_failures above the number of children throws at the first tick."""
    check(parallel_all("4"), {"a": "F", "b": "F", "c": "F"}, ["1 EXC"])


def test_parallel_all_zero_max_failures_always_fails():
    """ParallelAll max_failures=0: 0 failures >= 0, so FAILURE even when every child succeeds."""
    check(parallel_all("0"), {"a": "S", "b": "S", "c": "S"}, ["1 FAILURE | a=S b=S c=S"])


def test_parallel_all_skipped_children():
    """ParallelAll: all skipped -> SKIPPED; a skipped child counts as done for completion."""
    check(parallel_all("1"), {"a": "K", "b": "K", "c": "K"}, ["1 SKIPPED | a=K b=K c=K", "2 SKIPPED | a=K b=K c=K"],
          ticks=2)
    check(parallel_all("1"), {"a": "K", "b": "RS", "c": "S"}, ["1 RUNNING | a=K b=R c=S", "2 SUCCESS | a=K b=S"])


# ------------------------------------------------------ Reactive controls

def test_reactive_sequence_restarts_and_halts_later_running_child():
    """ReactiveSequence: a RUNNING child halts all others; an earlier child failing halts the running one."""
    check(f"<ReactiveSequence>{ABC}</ReactiveSequence>", {"a": "SSF", "b": "SR", "c": "R"},
          ["1 RUNNING | a=S b=S c=R", "2 RUNNING | a=S b=R c:halt", "3 FAILURE | a=F b:halt"])


def test_reactive_fallback_success_of_earlier_child_halts_running_child():
    """ReactiveFallback: the first child succeeding halts the RUNNING later child."""
    check(f"<ReactiveFallback>{stubs('a', 'b')}</ReactiveFallback>", {"a": "FFS", "b": "R"},
          ["1 RUNNING | a=F b=R", "2 RUNNING | a=F b=R", "3 SUCCESS | a=S b:halt"])


def test_reactive_controls_skipped_children():
    """Reactive controls: all children skipped -> SKIPPED; skipped ones are ignored otherwise."""
    check(f"<ReactiveSequence>{stubs('a', 'b')}</ReactiveSequence>", {"a": "K", "b": "K"},
          ["1 SKIPPED | a=K b=K", "2 SKIPPED | a=K b=K"], ticks=2)
    check(f"<ReactiveFallback>{stubs('a', 'b')}</ReactiveFallback>", {"a": "K", "b": "F"}, ["1 FAILURE | a=K b=F"])


# ---------------------------------------------- Sequence and SequenceWithMemory

def retried(control: str) -> str:
    return f'<RetryUntilSuccessful num_attempts="3"><{control}>{ABC}</{control}></RetryUntilSuccessful>'


def test_sequence_restarts_from_first_child_after_failure():
    """Sequence resets its index on FAILURE: the retry re-ticks a and b."""
    check(retried("Sequence"), {"a": "S", "b": "S", "c": "FS"},
          ["1 RUNNING | a=S b=S c=F", "2 SUCCESS | a=S b=S c=S"])


def test_sequence_with_memory_keeps_index_after_failure():
    """SequenceWithMemory does not reset its index on FAILURE, and yields after each instant child."""
    check(retried("SequenceWithMemory"), {"a": "S", "b": "S", "c": "FS"},
          ["1 RUNNING | a=S", "2 RUNNING | b=S", "3 SUCCESS | c=F c=S"])
    check(retried("SequenceWithMemory"), {"a": "S", "b": "S", "c": "FS"},
          ["1 SUCCESS | a=S b=S c=F c=S"], mode="once")


@pytest.mark.parametrize("control, third", [("SequenceWithMemory", "3 SUCCESS | b:halt b=S"),
                                            ("Sequence", "3 SUCCESS | b:halt a=S b=S")])
def test_sequence_with_memory_keeps_index_across_halt(control, third):
    """A halted SequenceWithMemory resumes at its remembered child (halt keeps current_child_idx_)."""
    tree = ('<Sequence><Script code="cnt := 0"/><RetryUntilSuccessful num_attempts="5"><ReactiveSequence>'
            f'<Script code="cnt += 1"/><ScriptCondition code="cnt != 3"/><{control}>{stubs("a", "b")}</{control}>'
            '</ReactiveSequence></RetryUntilSuccessful></Sequence>')
    check(tree, {"a": "RS", "b": "RS"}, ["1 RUNNING | a=R", "2 RUNNING | a=S b=R", third])


def test_sequence_and_fallback_skipped_children():
    """Sequence skips a SKIPPED child; Fallback with every child skipped is SKIPPED."""
    check(f"<Sequence>{stubs('a', 'b')}</Sequence>", {"a": "K", "b": "S"}, ["1 SUCCESS | a=K b=S"])
    check(f"<Fallback>{stubs('a', 'b')}</Fallback>", {"a": "K", "b": "K"},
          ["1 SKIPPED | a=K b=K", "2 SKIPPED | a=K b=K"], ticks=2)


# ------------------------------------------------------------- Async controls

@pytest.mark.parametrize("control, outcomes, mode, expected", [
    ("Sequence", {"a": "S", "b": "S"}, "exactly", ["1 SUCCESS | a=S b=S"]),
    ("AsyncSequence", {"a": "S", "b": "S"}, "exactly", ["1 RUNNING | a=S", "2 SUCCESS | b=S"]),
    ("AsyncSequence", {"a": "S", "b": "S"}, "once", ["1 SUCCESS | a=S b=S"]),
    ("AsyncSequence", {"a": "RS", "b": "S"}, "exactly", ["1 RUNNING | a=R", "2 SUCCESS | a=S b=S"]),
    ("Fallback", {"a": "F", "b": "S"}, "exactly", ["1 SUCCESS | a=F b=S"]),
    ("AsyncFallback", {"a": "F", "b": "S"}, "exactly", ["1 RUNNING | a=F", "2 SUCCESS | b=S"]),
    ("AsyncFallback", {"a": "F", "b": "S"}, "once", ["1 SUCCESS | a=F b=S"]),
])
def test_async_controls_yield_after_an_instant_child(control, outcomes, mode, expected):
    """Async controls return RUNNING (with a wake-up) after a child that finished from IDLE; tickOnce re-ticks."""
    check(f"<{control}>{stubs('a', 'b')}</{control}>", outcomes, expected, mode=mode)


def test_wake_up_signal_outlives_tick_exactly_once():
    """The wake-up flag left by tickExactlyOnce makes the next tickOnce re-tick at once (one shared flag)."""
    tree, book = build(f"<AsyncSequence>{stubs('a', 'b', 'c')}</AsyncSequence>", {"a": "S", "b": "S", "c": "S"})
    assert tree.tick_exactly_once() is RUNNING
    assert tree.wake_up is True
    assert tree.tick_once() is SUCCESS
    assert book.take_events() == ["a=S", "b=S", "c=S"]
    assert tree.wake_up is False


# ------------------------------------------------------ Repeat / RetryUntilSuccessful

def repeat(cycles: str) -> str:
    return f'<Repeat num_cycles="{cycles}"><Stub name="a"/></Repeat>'


def retry(attempts: str) -> str:
    return f'<RetryUntilSuccessful num_attempts="{attempts}"><Stub name="a"/></RetryUntilSuccessful>'


@pytest.mark.parametrize("make, letter", [(repeat, "S"), (retry, "F")])
@pytest.mark.parametrize("count, mode, expected", [
    ("0", "exactly", ["1 {end} |"]),
    ("0", "once", ["1 {end} |"]),
    ("1", "exactly", ["1 {end} | a={x}"]),
    ("1", "once", ["1 {end} | a={x}"]),
    ("3", "exactly", ["1 RUNNING | a={x}", "2 RUNNING | a={x}", "3 {end} | a={x}"]),
    ("3", "once", ["1 {end} | a={x} a={x} a={x}"]),
    ("-1", "exactly", ["1 RUNNING | a={x}", "2 RUNNING | a={x}", "3 RUNNING | a={x}"]),
])
def test_repeat_and_retry_counts_and_wake_up_yield(make, letter, count, mode, expected):
    """Repeat/Retry with 0, 1, 3, -1: 0 never ticks the child; each instant cycle yields in tickExactlyOnce only."""
    end = "SUCCESS" if letter == "S" else "FAILURE"
    check(make(count), {"a": letter}, [line.format(end=end, x=letter) for line in expected], ticks=3, mode=mode)


@pytest.mark.parametrize("make, letter", [(repeat, "S"), (retry, "F")])
def test_repeat_and_retry_forever_livelock_in_tick_once(make, letter):
    """Repeat/Retry -1 over an instant child: BT.CPP's tickOnce never returns; we stop with a livelock line."""
    lines = run_scripted(parse_document(document(make("-1"))), {"a": letter}, 3, "once")
    assert len(lines) == 1 and lines[0].error is not None and lines[0].livelock


def test_repeat_forever_with_running_child_returns_in_tick_once():
    """Repeat -1 in tickOnce: a RUNNING child ends the re-ticking (no wake-up is pending)."""
    check(repeat("-1"), {"a": "SR"}, ["1 RUNNING | a=S a=R", "2 RUNNING | a=R"], ticks=2, mode="once")


def test_repeat_does_not_yield_after_a_child_that_was_running():
    """Repeat yields only when the child finished from IDLE: after RUNNING -> SUCCESS it loops in the same tick."""
    check(repeat("3"), {"a": "RSRS"}, ["1 RUNNING | a=R", "2 RUNNING | a=S a=R", "3 SUCCESS | a=S a=S"])


def test_repeat_failure_and_skipped_child():
    """Repeat: a failing child fails the loop; a skipped child skips the decorator."""
    check(repeat("3"), {"a": "SF"}, ["1 RUNNING | a=S", "2 FAILURE | a=F"])
    check(repeat("3"), {"a": "K"}, ["1 SKIPPED | a=K", "2 SKIPPED | a=K"], ticks=2)


def test_retry_running_child_and_skipped_child():
    """Retry: RUNNING is passed up; after RUNNING -> FAILURE it retries in the same tick; SKIPPED skips."""
    check(retry("3"), {"a": "RFRS"}, ["1 RUNNING | a=R", "2 RUNNING | a=F a=R", "3 SUCCESS | a=S"])
    check(retry("3"), {"a": "K"}, ["1 SKIPPED | a=K", "2 SKIPPED | a=K"], ticks=2)
    check(retry("-1"), {"a": "FFFS"}, ["1 SUCCESS | a=F a=F a=F a=S"], mode="once")


# ---------------------------------------------------------------------- RunOnce

def test_run_once_runs_child_to_completion_then_skips():
    """RunOnce (then_skip=true): the child runs until it completes, then RunOnce is SKIPPED."""
    tree = ('<KeepRunningUntilFailure><Sequence><RunOnce><Stub name="a"/></RunOnce><Stub name="b"/>'
            '</Sequence></KeepRunningUntilFailure>')
    check(tree, {"a": "RS", "b": "SSF"},
          ["1 RUNNING | a=R", "2 RUNNING | a=S b=S", "3 RUNNING | b=S", "4 FAILURE | b=F"])


@pytest.mark.parametrize("then_skip, expected", [
    ("true", ["1 RUNNING | a=S", "2 FAILURE | b=F"]),
    ("false", ["1 RUNNING | a=S", "2 RUNNING |", "3 RUNNING |"]),
])
def test_run_once_then_skip_false_repeats_the_first_status(then_skip, expected):
    """RunOnce then_skip=false returns the child's first status forever (without ticking it); true skips."""
    tree = (f'<KeepRunningUntilFailure><Fallback><RunOnce then_skip="{then_skip}"><Stub name="a"/></RunOnce>'
            '<Stub name="b"/></Fallback></KeepRunningUntilFailure>')
    check(tree, {"a": "S", "b": "F"}, expected, ticks=3)


# ------------------------------------------------------------------- IfThenElse

def if_then_else(count: int) -> str:
    return f"<IfThenElse>{stubs(*'ctex'[:count])}</IfThenElse>"


def test_if_then_else_two_children_fails_on_false_condition():
    """IfThenElse with 2 children: a false condition is FAILURE."""
    check(if_then_else(2), {"c": "F", "t": "S"}, ["1 FAILURE | c=F"])


def test_if_then_else_three_children_runs_else_branch():
    """IfThenElse with 3 children: a false condition runs the else child until it completes."""
    check(if_then_else(3), {"c": "F", "t": "S", "e": "RF"}, ["1 RUNNING | c=F e=R", "2 FAILURE | e=F"])


def test_if_then_else_running_condition_then_branch():
    """IfThenElse: a RUNNING condition is re-ticked; the chosen branch is not re-evaluated while it runs."""
    check(if_then_else(3), {"c": "RS", "t": "RS", "e": "F"},
          ["1 RUNNING | c=R", "2 RUNNING | c=S t=R", "3 SUCCESS | t=S"])


def test_if_then_else_skipped_branch_is_skipped():
    """IfThenElse returns SKIPPED when the chosen branch is skipped."""
    check(if_then_else(3), {"c": "S", "t": "K", "e": "F"}, ["1 SKIPPED | c=S t=K", "2 SKIPPED | c=S t=K"], ticks=2)


def test_if_then_else_skipped_condition_throws():
    """IfThenElse with a SKIPPED condition throws ('Something unexpected happened')."""
    check(if_then_else(3), {"c": "K", "t": "S", "e": "F"}, ["1 EXC"])


def test_if_then_else_four_children_throws_at_tick():
    """IfThenElse with 4 children loads but throws at the first tick ('must have either 2 or 3 children')."""
    check(if_then_else(4), {"c": "S", "t": "S", "e": "F", "x": "S"}, ["1 EXC"])


# ------------------------------------------------------------------ WhileDoElse

def while_do_else(branches: str) -> str:
    return counted(f'<WhileDoElse><ScriptCondition code="cnt &lt; 3"/>{branches}</WhileDoElse>')


def test_while_do_else_switching_branch_halts_the_other():
    """WhileDoElse re-checks the condition every tick; switching to the else branch halts the do branch."""
    check(while_do_else(stubs("d", "e")), {"d": "R", "e": "RS"},
          ["1 RUNNING | d=R", "2 RUNNING | d=R", "3 RUNNING | d:halt e=R", "4 SUCCESS | e=S"])


def test_while_do_else_two_children_false_condition_halts_and_fails():
    """WhileDoElse with 2 children: a false condition halts the running do branch and is FAILURE."""
    check(while_do_else(stubs("d")), {"d": "R"}, ["1 RUNNING | d=R", "2 RUNNING | d=R", "3 FAILURE | d:halt"])


def test_while_do_else_skipped_condition_throws():
    """WhileDoElse with a SKIPPED condition returns IDLE, which BT.CPP refuses (setStatus(IDLE) throws)."""
    check(f"<Sequence><WhileDoElse>{stubs('c', 'd', 'e')}</WhileDoElse></Sequence>",
          {"c": "K", "d": "R", "e": "R"}, ["1 EXC"])


def test_while_do_else_four_children_throws_at_tick():
    """WhileDoElse with 4 children throws at the first tick."""
    check(f"<WhileDoElse>{stubs('c', 'd', 'e', 'f')}</WhileDoElse>", {"c": "S", "d": "R", "e": "R", "f": "S"},
          ["1 EXC"])


# ----------------------------------------------------------------------- Switch

def switch2(code: str, case_1: str, case_2: str = "2") -> str:
    return (f'<Sequence><Script code="{code}"/><Switch2 variable="{{v}}" case_1="{case_1}" case_2="{case_2}">'
            f'{stubs("a", "b", "d")}</Switch2></Sequence>')


SWITCH = {"a": "S", "b": "S", "d": "S"}


@pytest.mark.parametrize("code, case_1, picked", [
    ("v := 1", "1", "a"),
    ("v := 2", "1", "b"),
    ("v := 3", "1", "d"),
    ("v := 1", "1.0", "a"),
    ("v := 1.0", "1", "a"),
    ("v := &apos;1.0&apos;", "1", "a"),
    ("v := &apos;1&apos;", "1.0", "a"),
    ("v := &apos;01&apos;", "1", "a"),
    ("v := &apos;abc&apos;", "abc", "a"),
    ("v := 0.1 + 0.2", "0.3", "a"),
    ("v := &apos;1.00000001&apos;", "1", "a"),
])
def test_switch_matches_text_integers_and_reals(code, case_1, picked):
    """Switch2 compares as text, then as integers, then as reals within float epsilon ("1" == "1.0")."""
    check(switch2(code, case_1), SWITCH, [f"1 SUCCESS | {picked}=S"])


@pytest.mark.parametrize("text", ["1abc", " 1", "1 ", "+1"])
def test_switch_numbers_must_be_the_whole_text(text):
    """BT.CPP 4.10's CheckStringEquality needs from_chars to consume the whole text (4.8.2 did not)."""
    assert ours(switch2(f"v := &apos;{text}&apos;", "1"), SWITCH) == ["1 SUCCESS | d=S"]


def test_switch_missing_variable_goes_to_default():
    """Switch2 with an unset variable ticks the default (last) child."""
    check(f'<Switch2 variable="{{v}}" case_1="1" case_2="2">{stubs("a", "b", "d")}</Switch2>', SWITCH,
          ["1 SUCCESS | d=S"])


def test_switch_changing_case_halts_the_running_child():
    """Switch3 halts the previously running child when the variable selects another one."""
    tree = ('<Sequence><Script code="cnt := 0"/><ReactiveSequence><Script code="cnt += 1; v := \'c\' .. cnt"/>'
            f'<Switch3 variable="{{v}}" case_1="c1" case_2="c2" case_3="c3">{stubs("a", "b", "c", "d")}</Switch3>'
            '</ReactiveSequence></Sequence>')
    check(tree, {"a": "R", "b": "R", "c": "R", "d": "S"},
          ["1 RUNNING | a=R", "2 RUNNING | a:halt b=R", "3 RUNNING | b:halt c=R", "4 SUCCESS | c:halt d=S"])


def test_switch_skipped_child_and_wrong_child_count():
    """Switch: a skipped case child makes it SKIPPED; cases+1 children are required (throws at tick)."""
    check(f'<Switch2 variable="1" case_1="1" case_2="2">{stubs("a", "b", "d")}</Switch2>',
          {"a": "K", "b": "S", "d": "S"},
          ["1 SKIPPED | a=K", "2 SKIPPED | a=K"], ticks=2)
    check(f'<Switch2 variable="1" case_1="1" case_2="2">{stubs("a", "b")}</Switch2>', {"a": "S", "b": "S"}, ["1 EXC"])


# ------------------------------------------- Inverter / Force* / KeepRunningUntilFailure

@pytest.mark.parametrize("decorator, after_s, after_f, skipped", [
    ("Inverter", "FAILURE", "SUCCESS", "SKIPPED"),
    ("ForceSuccess", "SUCCESS", "SUCCESS", "SKIPPED"),
    ("ForceFailure", "FAILURE", "FAILURE", "SKIPPED"),
])
def test_status_decorators_pass_running_and_skipped(decorator, after_s, after_f, skipped):
    """Inverter/ForceSuccess/ForceFailure pass RUNNING and SKIPPED through and map the completed status."""
    tree = f'<{decorator}><Stub name="a"/></{decorator}>'
    check(tree, {"a": "RS"}, ["1 RUNNING | a=R", f"2 {after_s} | a=S"])
    check(tree, {"a": "RF"}, ["1 RUNNING | a=R", f"2 {after_f} | a=F"])
    check(tree, {"a": "K"}, [f"1 {skipped} | a=K", f"2 {skipped} | a=K"], ticks=2)


def test_keep_running_until_failure():
    """KeepRunningUntilFailure: SUCCESS becomes RUNNING (child reset), FAILURE ends it."""
    tree = '<KeepRunningUntilFailure><Stub name="a"/></KeepRunningUntilFailure>'
    check(tree, {"a": "RSF"}, ["1 RUNNING | a=R", "2 RUNNING | a=S", "3 FAILURE | a=F"])


def test_keep_running_until_failure_skipped_child_returns_own_status():
    """KeepRunningUntilFailure with a SKIPPED child returns its own status, RUNNING (not SKIPPED)."""
    tree = '<Sequence><KeepRunningUntilFailure><Stub name="a"/></KeepRunningUntilFailure><Stub name="b"/></Sequence>'
    check(tree, {"a": "SK", "b": "S"}, ["1 RUNNING | a=S", "2 RUNNING | a=K", "3 RUNNING | a=K"], ticks=3)


# ------------------------------------------------------------------ Precondition

def test_precondition_decorator_else_status():
    """Precondition: a false 'if' returns the 'else' status (SKIPPED lets the Sequence go on)."""
    check('<Sequence><Script code="ok := false"/><Precondition if="ok" else="SKIPPED"><Stub name="a"/>'
          '</Precondition><Stub name="b"/></Sequence>', {"a": "S", "b": "S"}, ["1 SUCCESS | b=S"])
    check('<Sequence><Script code="ok := false"/><Precondition if="ok" else="FAILURE"><Stub name="a"/>'
          '</Precondition><Stub name="b"/></Sequence>', {"a": "S", "b": "S"}, ["1 FAILURE |"])


def test_precondition_decorator_is_not_re_evaluated_while_child_runs():
    """Precondition checks 'if' only before the child starts; a running child continues after it turns false."""
    check(counted('<Precondition if="cnt == 1"><Stub name="a"/></Precondition>'), {"a": "RRS"},
          ["1 RUNNING | a=R", "2 RUNNING | a=R", "3 SUCCESS | a=S"])


# ------------------------------------------------------------ pre/post conditions

@pytest.mark.parametrize("attribute, outcomes, last", [
    ("_skipIf", {"a": "RRS"}, "3 SUCCESS | a=S"),
    ("_successIf", {"a": "RRF"}, "3 FAILURE | a=F"),
    ("_failureIf", {"a": "RRS"}, "3 SUCCESS | a=S"),
])
def test_pre_conditions_are_only_evaluated_when_idle(attribute, outcomes, last):
    """_skipIf/_successIf/_failureIf turning true while the node is RUNNING are ignored."""
    check(counted(f'<Stub name="a" {attribute}="cnt &gt;= 2"/>'), outcomes,
          ["1 RUNNING | a=R", "2 RUNNING | a=R", last])


@pytest.mark.parametrize("attribute, result", [("_skipIf", "SKIPPED"), ("_successIf", "SUCCESS"),
                                               ("_failureIf", "FAILURE"), ("_while", "SKIPPED")])
def test_pre_conditions_on_an_idle_node_replace_the_tick(attribute, result):
    """On an IDLE node a true _skipIf/_successIf/_failureIf (or a false _while) decides without ticking it."""
    script = "false" if attribute == "_while" else "true"
    check(f'<Stub name="a" {attribute}="{script}"/>', {"a": "R"}, [f"1 {result} |"], ticks=1)


def test_skipped_node_keeps_its_idle_status():
    """A node returning SKIPPED keeps its IDLE status (executeTick never stores SKIPPED)."""
    tree, book = build('<Stub name="a" _skipIf="true"/>', {"a": "S"})
    assert tree.tick_exactly_once() is SKIPPED
    assert tree.root.status is IDLE and book.take_events() == []


def test_pre_conditions_are_checked_in_order():
    """_failureIf is checked before _successIf, which is checked before _skipIf."""
    check('<Stub name="a" _failureIf="true" _successIf="true"/>', {"a": "S"}, ["1 FAILURE |"])
    check('<Stub name="a" _successIf="true" _skipIf="true"/>', {"a": "F"}, ["1 SUCCESS |"])


def test_while_halts_a_running_node_when_it_turns_false():
    """_while is re-checked while RUNNING: false halts the node (running _onHalted) and it is SKIPPED."""
    tree = counted('<Stub name="a" _while="cnt &lt; 3" _onHalted="h := cnt"/><ScriptCondition code="h == 3"/>')
    check(tree, {"a": "R"}, ["1 RUNNING | a=R", "2 RUNNING | a=R", "3 SUCCESS | a:halt"])


def test_post_conditions_success_and_always():
    """_onSuccess and _post run when the node completes with SUCCESS, not while it is RUNNING."""
    tree, _ = build('<Sequence><Script code="n := 0"/><Stub name="a" _onSuccess="res := \'ok\'" '
                    '_onFailure="res := \'ko\'" _post="n += 1"/></Sequence>', {"a": "RS"})
    assert tree.tick_exactly_once() is RUNNING
    assert tree.blackboard.get("res") is None and tree.blackboard.get("n") == 0
    assert tree.tick_exactly_once() is SUCCESS
    assert tree.blackboard.get("res") == "ok" and tree.blackboard.get("n") == 1


def test_post_conditions_failure():
    """_onFailure and _post run on FAILURE; _onSuccess does not."""
    tree, _ = build('<Stub name="a" _onSuccess="res := \'ok\'" _onFailure="res := \'ko\'" _post="p := \'done\'"/>',
                    {"a": "F"})
    assert tree.tick_exactly_once() is FAILURE
    assert tree.blackboard.get("res") == "ko" and tree.blackboard.get("p") == "done"


def test_post_conditions_follow_a_pre_condition_result():
    """A _successIf result still runs _onSuccess (post-conditions follow executeTick's status)."""
    check('<Sequence><Script code="r := 0"/><Stub name="a" _successIf="true" _onSuccess="r := 1"/>'
          '<ScriptCondition code="r == 1"/></Sequence>', {"a": "RS"}, ["1 SUCCESS |"])
    check('<Sequence><Script code="r := 0"/><Stub name="a" _skipIf="true" _post="r := 1"/>'
          '<ScriptCondition code="r == 0"/></Sequence>', {"a": "RS"}, ["1 SUCCESS |"])


def test_on_halted_runs_when_a_parent_halts_the_node():
    """_onHalted runs when a RUNNING node is halted by its parent; _post does not."""
    tree, book = build('<ReactiveSequence><ScriptCondition code="go"/>'
                       '<Stub name="a" _onHalted="halted := \'yes\'" _post="post := \'yes\'"/></ReactiveSequence>',
                       {"a": "R"}, blackboard={"go": True})
    assert tree.tick_exactly_once() is RUNNING
    tree.blackboard.set("go", False)
    assert tree.tick_exactly_once() is FAILURE
    assert book.take_events() == ["a=R", "a:halt"]
    assert tree.blackboard.get("halted") == "yes" and tree.blackboard.get("post") is None


# --------------------------------------------------------------------- TryCatch

def try_catch(attributes: str = "") -> str:
    return f"<TryCatch{attributes}>{ABC}</TryCatch>"


@pytest.mark.parametrize("outcomes, expected", [
    ({"a": "S", "b": "RS", "c": "S"}, ["1 RUNNING | a=S b=R", "2 SUCCESS | b=S"]),
    ({"a": "S", "b": "F", "c": "S"}, ["1 FAILURE | a=S b=F c=S"]),
    ({"a": "F", "b": "S", "c": "RRS"}, ["1 RUNNING | a=F c=R", "2 RUNNING | c=R", "3 FAILURE | c=S"]),
    ({"a": "S", "b": "F", "c": "K"}, ["1 FAILURE | a=S b=F c=K"]),
    ({"a": "S", "b": "K", "c": "S"}, ["1 SUCCESS | a=S b=K"]),
    ({"a": "K", "b": "K", "c": "S"}, ["1 SKIPPED | a=K b=K", "2 SKIPPED | a=K b=K"]),
])
def test_try_catch(outcomes, expected):
    """TryCatch: try children as a Sequence; a failure runs the catch child to completion, then FAILURE."""
    check(try_catch(), outcomes, expected, ticks=len(expected), oracle=False)


def test_try_catch_needs_two_children():
    """TryCatch with a single child is refused when the tree is built."""
    check('<TryCatch><Stub name="a"/></TryCatch>', {"a": "S"}, ["0 EXC"], oracle=False)


@pytest.mark.parametrize("catch, events", [("S", ["a:halt", "c=S"]), ("R", ["a:halt", "c=R", "c:halt"])])
def test_try_catch_catch_on_halt_runs_the_catch_child(catch, events):
    """TryCatch catch_on_halt=true: halting the try block ticks the catch child once (halted if RUNNING)."""
    tree, book = build(try_catch(' catch_on_halt="true"'), {"a": "R", "b": "S", "c": catch})
    assert tree.tick_exactly_once() is RUNNING
    book.take_events()
    tree.halt_tree()
    assert book.take_events() == events


def test_try_catch_without_catch_on_halt_only_halts():
    """TryCatch (catch_on_halt=false, the default): a halt does not tick the catch child."""
    tree, book = build(try_catch(), {"a": "R", "b": "S", "c": "S"})
    tree.tick_exactly_once()
    book.take_events()
    tree.halt_tree()
    assert book.take_events() == ["a:halt"]


def test_try_catch_halted_inside_catch_does_not_rerun_it():
    """TryCatch halted while the catch child runs just halts it (catch_on_halt applies to the try block)."""
    tree, book = build(try_catch(' catch_on_halt="true"'), {"a": "F", "b": "S", "c": "R"})
    assert tree.tick_exactly_once() is RUNNING
    assert book.take_events() == ["a=F", "c=R"]
    tree.halt_tree()
    assert book.take_events() == ["c:halt"]


# ----------------------------------------------------------- Timeout / Delay / Sleep

def test_timeout_halts_the_child_and_fails_on_the_next_tick():
    """Timeout msec=100, ticks every 50 ms: the timer halts the child at 100 ms, the next tick is FAILURE."""
    tree = '<Timeout msec="100"><Stub name="a"/></Timeout>'
    for mode in ("exactly", "once"):
        check(tree, {"a": "R"}, ["1 RUNNING | a=R", "2 RUNNING | a=R", "3 FAILURE | a:halt"], mode=mode,
              oracle=False, period_ms=50)


def test_timeout_child_finishing_in_time_cancels_the_timer():
    """Timeout: a child completing before the deadline returns its status and cancels the timer."""
    check('<Timeout msec="100"><Stub name="a"/></Timeout>', {"a": "RS"}, ["1 RUNNING | a=R", "2 SUCCESS | a=S"],
          oracle=False, period_ms=50)
    tree, _ = build('<Timeout msec="100"><Stub name="a"/></Timeout>', {"a": "RS"})
    tree.tick_exactly_once()
    assert tree.clock.pending() == 1
    assert tree.tick_exactly_once() is SUCCESS
    assert tree.clock.pending() == 0


def test_timeout_without_time_passing_never_fires():
    """Timeout on the simulated clock: with no time passing the child keeps running; msec=0 sets no timer."""
    check('<Timeout msec="100"><Stub name="a"/></Timeout>', {"a": "R"},
          ["1 RUNNING | a=R", "2 RUNNING | a=R", "3 RUNNING | a=R"], ticks=3, oracle=False)
    check('<Timeout msec="0"><Stub name="a"/></Timeout>', {"a": "RRS"},
          ["1 RUNNING | a=R", "2 RUNNING | a=R", "3 SUCCESS | a=S"], oracle=False, period_ms=500)


def test_timeout_halted_by_parent_cancels_its_timer():
    """Halting a Timeout cancels its timer (BT.CPP's timer_.cancelAll())."""
    tree, book = build('<Timeout msec="100"><Stub name="a"/></Timeout>', {"a": "R"})
    tree.tick_exactly_once()
    assert tree.clock.pending() == 1
    tree.halt_tree()
    assert tree.clock.pending() == 0 and book.take_events() == ["a=R", "a:halt"]


def test_delay_ticks_the_child_only_after_the_timer():
    """Delay delay_msec=100, ticks every 40 ms: the child is first ticked at 120 ms (re-ticked at once in tickOnce)."""
    tree = '<Delay delay_msec="100"><Stub name="a"/></Delay>'
    check(tree, {"a": "RS"}, ["1 RUNNING |", "2 RUNNING |", "3 RUNNING |", "4 RUNNING | a=R", "5 SUCCESS | a=S"],
          ticks=8, oracle=False, period_ms=40)
    check(tree, {"a": "RS"}, ["1 RUNNING |", "2 RUNNING |", "3 RUNNING |", "4 SUCCESS | a=R a=S"],
          ticks=8, mode="once", oracle=False, period_ms=40)


def test_delay_halted_before_the_timer_cancels_it():
    """Halting a Delay before its timer fires cancels the timer; the child was never ticked."""
    tree, book = build('<Delay delay_msec="100"><Stub name="a"/></Delay>', {"a": "S"})
    assert tree.tick_exactly_once() is RUNNING
    tree.halt_tree()
    assert tree.clock.pending() == 0 and book.take_events() == []


def test_sleep_succeeds_after_msec():
    """Sleep msec=100 every 30 ms: RUNNING until the timer fired (tick 5, at 120 ms); msec=0 succeeds at once."""
    check('<Sequence><Sleep msec="100"/><Stub name="a"/></Sequence>', {"a": "S"},
          ["1 RUNNING |", "2 RUNNING |", "3 RUNNING |", "4 RUNNING |", "5 SUCCESS | a=S"],
          ticks=8, oracle=False, period_ms=30)
    check('<Sequence><Sleep msec="0"/><Stub name="a"/></Sequence>', {"a": "S"}, ["1 SUCCESS | a=S"])


def test_tick_while_running_wakes_early_on_a_timer():
    """tick_while_running sleeps on the simulated clock and wakes as soon as Sleep's timer fires."""
    tree, book = build('<Sequence><Sleep msec="100"/><Stub name="a"/></Sequence>', {"a": "S"})
    assert tree.tick_while_running(sleep_ms=30) is SUCCESS
    assert tree.clock.now_ms() == 100
    assert tree.root_ticks == 5
    assert book.take_events() == ["a=S"]


def test_tick_while_running_timeout_wakes_and_fails():
    """tick_while_running over a Timeout: the timer halts the child at 100 ms and wakes the loop, FAILURE."""
    tree, book = build('<Timeout msec="100"><Stub name="a"/></Timeout>', {"a": "R"})
    assert tree.tick_while_running(sleep_ms=30) is FAILURE
    assert tree.clock.now_ms() == 100
    assert book.take_events() == ["a=R"] * 4 + ["a:halt"]


def test_sleep_halted_cancels_its_timer():
    """Halting a running Sleep cancels its timer (onHalted)."""
    tree, _ = build('<Sleep msec="100"/>')
    assert tree.tick_exactly_once() is RUNNING
    tree.halt_tree()
    assert tree.clock.pending() == 0


# ------------------------------------------------------------ Blackboard, SubTree

def test_subtree_remapping_reads_and_writes_the_parent_entry():
    """SubTree port="{key}" remaps an inner key onto the caller's entry, both ways."""
    xml = document('<Sequence><Script code="outer := 5"/><SubTree ID="Sub" inner="{outer}" res="{result}"/>'
                   '<ScriptCondition code="result == 6"/></Sequence>',
                   Sub='<Sequence><Script code="res := inner + 1"/><Stub name="a"/></Sequence>')
    check(xml, {"a": "S"}, ["1 SUCCESS | a=S"])
    tree, _ = build(xml, {"a": "S"})
    tree.tick_once()
    assert tree.blackboard.get("result") == 6
    assert "res" not in tree.blackboard.keys()


def test_subtree_remapping_shorthand_equals():
    """SubTree port="{=}" is shorthand for port="{port}" (same key name in the caller)."""
    check(document('<Sequence><Script code="outer := 5"/><SubTree ID="Sub" outer="{=}"/>'
                   '<ScriptCondition code="outer == 6"/></Sequence>', Sub='<Script code="outer += 1"/>'), {},
          ["1 SUCCESS |"])


SUB_WITH_MODEL = ('<root BTCPP_format="4" main_tree_to_execute="Main"><BehaviorTree ID="Main"><Sequence>'
                  '<Script code="g := 4"/><SubTree ID="Sub" {remap}/></Sequence></BehaviorTree>'
                  '<BehaviorTree ID="Sub"><Sequence><ScriptCondition code="goal == 4"/><Stub name="a"/></Sequence>'
                  '</BehaviorTree><TreeNodesModel><SubTree ID="Sub"><input_port name="goal" {default}/></SubTree>'
                  '</TreeNodesModel></root>')


@pytest.mark.parametrize("remap, default, expected", [
    ("", "", ["0 EXC"]),                      # mandatory model port not remapped: refused at load
    ("", 'default="{g}"', ["1 SUCCESS | a=S"]),  # the model's default remapping is used
    ('goal="{g}"', "", ["1 SUCCESS | a=S"]),
    ('_autoremap="true"', 'default="{g}"', ["1 EXC"]),  # autoremap skips the defaults: goal is not found
])
def test_subtree_model_ports(remap, default, expected):
    """A <TreeNodesModel> SubTree port must be remapped unless it has a default (not applied with _autoremap)."""
    # the oracle drops TreeNodesModel, so this is checked against xml_parsing.cpp only
    check(SUB_WITH_MODEL.format(remap=remap, default=default), {"a": "S"}, expected, oracle=False)


def _subtree_board(literal: str):
    tree, _ = build(document('<SubTree ID="Sub" lit="' + literal + '"/>', Sub='<AlwaysSuccess/>'))
    return tree.subtrees[1][2].blackboard


@pytest.mark.parametrize("literal, value", [
    ("42", 42), ("-7", -7), ("3000000000", 3000000000), ("2.5", 2.5), ("5.", 5.0), ("1e3", 1000.0),
    ("hello", "hello"), ("1;2;3", "1;2;3"), ("+5", "+5"), (" 5", " 5"), ("true", "true"), ("0x1A", "0x1A"),
])
def test_subtree_literal_remapping_is_typed(literal, value):
    """BT.CPP 4.10 stores a SubTree literal as int, else double (from_chars, whole text), else string."""
    stored = _subtree_board(literal).get("lit")
    assert stored == value and type(stored) is type(value)


@pytest.mark.parametrize("literal", ["inf", "-inf", "Infinity"])
def test_subtree_literal_inf_is_a_double(literal):
    """SubTree literal "inf": std::from_chars<double> parses it (chars_format::general), so it is stored as double."""
    stored = _subtree_board(literal).get("lit")
    assert isinstance(stored, float) and math.isinf(stored)


def test_subtree_literal_out_of_range_double_stays_a_string():
    """SubTree literal "1e400": from_chars fails with result_out_of_range, so 4.10 keeps the string."""
    assert _subtree_board("1e400").get("lit") == "1e400"


def test_subtree_without_remapping_is_isolated():
    """A SubTree without remapping or _autoremap does not see the caller's entries (script throws)."""
    check(document('<Sequence><Script code="x := 1"/><SubTree ID="Sub"/></Sequence>',
                   Sub='<Sequence><ScriptCondition code="x == 1"/><Stub name="a"/></Sequence>'), {"a": "S"}, ["1 EXC"])


def test_subtree_autoremap_shares_entries_both_ways():
    """_autoremap="true" maps every inner key onto the caller's key of the same name."""
    xml = document('<Sequence><Script code="x := 1"/><SubTree ID="Sub" _autoremap="true"/>'
                   '<ScriptCondition code="y == 3"/></Sequence>',
                   Sub='<Sequence><Script code="y := x + 2; _mine := 7"/><Stub name="a"/></Sequence>')
    check(xml, {"a": "S"}, ["1 SUCCESS | a=S"])
    tree, _ = build(xml, {"a": "S"})
    tree.tick_once()
    assert tree.blackboard.get("y") == 3
    assert tree.blackboard.get("_mine") is None
    assert tree.subtrees[1][2].blackboard.get("_mine") == 7


def test_subtree_autoremap_keeps_private_keys_private():
    """Keys starting with '_' are not autoremapped: the SubTree cannot read the caller's _p."""
    check(document('<Sequence><Script code="_p := 2"/><SubTree ID="Sub" _autoremap="true"/></Sequence>',
                   Sub='<Sequence><ScriptCondition code="_p == 2"/><Stub name="a"/></Sequence>'), {"a": "S"}, ["1 EXC"])


def test_at_key_names_the_root_blackboard():
    """'@key' reads and writes the root blackboard from any SubTree depth."""
    xml = document('<Sequence><Script code="x := 1"/><SubTree ID="Sub"/><ScriptCondition code="y == 9"/></Sequence>',
                   Sub='<SubTree ID="Deep"/>',
                   Deep='<Sequence><ScriptCondition code="@x == 1"/><Script code="@y := 9"/><Stub name="a"/>'
                        '</Sequence>')
    check(xml, {"a": "S"}, ["1 SUCCESS | a=S"])
    tree, _ = build(xml, {"a": "S"})
    tree.tick_once()
    assert tree.blackboard.get("y") == 9


def test_set_blackboard_literal_copy_and_unset():
    """SetBlackboard writes a literal or copies another entry's value; UnsetBlackboard removes the key."""
    xml = ('<Sequence><SetBlackboard output_key="w" value="hello"/><ScriptCondition code="w == \'hello\'"/>'
           '<Script code="n := 5"/><SetBlackboard output_key="k" value="{n}"/><ScriptCondition code="k == 5"/>'
           '<UnsetBlackboard key="n"/><Stub name="a"/></Sequence>')
    check(xml, {"a": "S"}, ["1 SUCCESS | a=S"])
    tree, _ = build(xml, {"a": "S"})
    tree.tick_once()
    assert tree.blackboard.get("w") == "hello" and tree.blackboard.get("k") == 5
    assert tree.blackboard.find("n") is None


@pytest.mark.parametrize("tree, expected", ids=["literal-then-copy", "copy-of-script-string", "entry-watched"],
                         argvalues=[
    # k is declared AnyTypeAllowed by the second node's value="{k}": the literal is lost, the copy fails
    ('<Sequence><SetBlackboard output_key="k" value="hello"/><SetBlackboard output_key="k2" value="{k}"/></Sequence>',
     ["1 FAILURE |"]),
    # k2 is created with k's AnyTypeAllowed info, so the copied string is lost and the script finds k2 empty
    ('<Sequence><Script code="k := \'hello\'"/><SetBlackboard output_key="k2" value="{k}"/>'
     '<ScriptCondition code="k2 == \'hello\'"/></Sequence>', ["1 EXC"]),
    # k is declared BT::Any by WasEntryUpdated: its converter is convertFromString<Any>, which throws
    ('<Sequence><SetBlackboard output_key="k" value="hello"/><WasEntryUpdated entry="{k}"/></Sequence>', ["1 EXC"]),
])
def test_set_blackboard_string_into_a_generic_entry(tree, expected):
    """SetBlackboard with a string value into an entry a generic port declared: BT.CPP empties it (or throws)."""
    check(tree, {}, expected)


def test_set_blackboard_converts_to_the_declared_type():
    """SetBlackboard's string value is parsed into the type a port declared for the entry (int for Repeat)."""
    check('<Sequence><SetBlackboard output_key="k" value="2"/><Repeat num_cycles="{k}"><Stub name="a"/></Repeat>'
          '</Sequence>', {"a": "S"}, ["1 RUNNING | a=S", "2 SUCCESS | a=S"])


def test_set_blackboard_from_an_empty_entry_fails():
    """SetBlackboard value="{nokey}" (declared by the port but never written) returns FAILURE."""
    check('<Sequence><SetBlackboard output_key="k2" value="{nokey}"/><Stub name="a"/></Sequence>', {"a": "S"},
          ["1 FAILURE |"])


def test_unset_blackboard_only_touches_the_local_scope():
    """UnsetBlackboard in a SubTree does not remove a remapped entry of the caller."""
    check(document('<Sequence><Script code="x := 1"/><SubTree ID="Sub" x="{x}"/><ScriptCondition code="x == 1"/>'
                   '</Sequence>', Sub='<Sequence><UnsetBlackboard key="x"/><Stub name="a"/></Sequence>'),
          {"a": "S"}, ["1 SUCCESS | a=S"])


WRITE_UNLESS_2 = ('<Script code="cnt += 1"/><Fallback><Sequence><ScriptCondition code="cnt != 2"/>'
                  '<Script code="v := cnt"/></Sequence><AlwaysSuccess/></Fallback>')


def three_rounds(body: str) -> str:
    return (f'<Sequence><Script code="cnt := 0"/><Repeat num_cycles="3"><Sequence>{WRITE_UNLESS_2}{body}'
            '</Sequence></Repeat></Sequence>')


def test_was_entry_updated():
    """WasEntryUpdated is SUCCESS when the entry's sequence_id changed since its last tick (v unwritten in round 2)."""
    check(three_rounds('<Fallback><WasEntryUpdated entry="v"/><Stub name="no"/></Fallback><Stub name="a"/>'),
          {"a": "S", "no": "S"}, ["1 RUNNING | a=S", "2 RUNNING | no=S a=S", "3 SUCCESS | a=S"])
    check('<Fallback><WasEntryUpdated entry="ghost"/><Stub name="no"/></Fallback>', {"no": "S"}, ["1 SUCCESS | no=S"])


def test_skip_unless_updated():
    """SkipUnlessUpdated ticks its child only when the entry was written; a RUNNING child is finished first."""
    check(three_rounds('<SkipUnlessUpdated entry="v"><Stub name="a"/></SkipUnlessUpdated>'), {"a": "S"},
          ["1 RUNNING | a=S", "2 RUNNING |", "3 SUCCESS | a=S"])
    check(three_rounds('<SkipUnlessUpdated entry="{v}"><Stub name="a"/></SkipUnlessUpdated>'), {"a": "RS"},
          ["1 RUNNING | a=R", "2 RUNNING | a=S", "3 SUCCESS | a=S"])


def test_wait_value_update():
    """WaitValueUpdate is RUNNING until the entry is written, then ticks its child."""
    check(counted('<Fallback><Sequence><ScriptCondition code="cnt == 3"/><Script code="v := cnt"/></Sequence>'
                  '<AlwaysSuccess/></Fallback><WaitValueUpdate entry="v"><Stub name="a"/></WaitValueUpdate>'),
          {"a": "S"}, ["1 RUNNING |", "2 RUNNING |", "3 SUCCESS | a=S"])


def test_loop_int_over_a_static_queue_writes_value():
    """LoopInt queue="1;2;3" pops one item per child run into {value}, RUNNING until the queue is empty."""
    xml = ('<Sequence><Script code="s := 0"/><LoopInt queue="1;2;3" value="{value}"><Sequence>'
           '<Script code="s += value"/><Stub name="a"/></Sequence></LoopInt></Sequence>')
    check(xml, {"a": "S"}, ["1 RUNNING | a=S", "2 RUNNING | a=S", "3 RUNNING | a=S", "4 SUCCESS |"])
    tree, _ = build(xml, {"a": "S"})
    while tree.tick_exactly_once() is RUNNING:
        pass
    assert tree.blackboard.get("value") == 3 and tree.blackboard.get("s") == 6


def test_loop_int_running_and_failing_child_and_empty_queue():
    """LoopInt: a RUNNING child keeps the item; a failing child fails the loop; empty queue -> if_empty."""
    check('<LoopInt queue="1;2;3" value="{value}"><Stub name="a"/></LoopInt>', {"a": "SRSF"},
          ["1 RUNNING | a=S", "2 RUNNING | a=R", "3 RUNNING | a=S", "4 FAILURE | a=F"])
    check('<LoopInt queue="" value="{value}" if_empty="FAILURE"><Stub name="a"/></LoopInt>', {"a": "S"},
          ["1 FAILURE |"])


def test_loop_queue_from_a_blackboard_string():
    """A Loop's queue may be a blackboard string "4;5", parsed once when the loop starts."""
    check('<Sequence><Script code="q := \'4;5\'"/><LoopInt queue="{q}" value="{value}"><Stub name="a"/></LoopInt>'
          '</Sequence>', {"a": "S"}, ["1 RUNNING | a=S", "2 RUNNING | a=S", "3 SUCCESS |"])


def test_loop_bad_static_queue_is_refused_at_build():
    """LoopInt queue="1;x" cannot be converted: the tree is refused when built."""
    check('<LoopInt queue="1;x" value="{v}"><Stub name="a"/></LoopInt>', {"a": "S"}, ["0 EXC"])


def test_port_type_clash_raises_tree_build_error():
    """A key used by an int port and then by a bool port is refused at build time."""
    xml = ('<Sequence><Repeat num_cycles="{k}"><Stub name="a"/></Repeat>'
           '<RunOnce then_skip="{k}"><Stub name="b"/></RunOnce></Sequence>')
    with pytest.raises(TreeBuildError, match=r"\[k\]"):
        build(xml, {"a": "S", "b": "S"})
    check(xml, {"a": "S", "b": "S"}, ["0 EXC"])


def test_port_type_string_first_then_int_is_accepted():
    """A key declared by a string port may then be used by an int port (BT.CPP's special case), not the reverse."""
    # it loads (no "0 EXC"); Repeat then finds k empty at the first tick
    check(f'<Sequence><Switch2 variable="{{k}}" case_1="1" case_2="2">{ABC}</Switch2>'
          '<Repeat num_cycles="{k}"><Stub name="d"/></Repeat></Sequence>', {"a": "S", "b": "S", "c": "S", "d": "S"},
          ["1 EXC"])
    check(f'<Sequence><Repeat num_cycles="{{k}}"><Stub name="d"/></Repeat>'
          f'<Switch2 variable="{{k}}" case_1="1" case_2="2">{ABC}</Switch2></Sequence>',
          {"a": "S", "b": "S", "c": "S", "d": "S"}, ["0 EXC"])


def test_script_assignment_into_an_empty_string_typed_entry_keeps_the_number():
    """`v := 1; v := 2` where Switch2's string port declared {v}: BT.CPP stores ints and picks case 2."""
    check(switch2("v := 1", "1").replace('<Switch2', '<Script code="v := 2"/><Switch2'), SWITCH, ["1 SUCCESS | b=S"])


def test_script_compound_assignment_on_an_empty_string_typed_entry():
    """`v := 0; v += 1` where Switch2's string port declared {v}: BT.CPP computes 1 and picks case 1."""
    check(switch2("v := 0", "1").replace('<Switch2', '<Script code="v += 1"/><Switch2'), SWITCH, ["1 SUCCESS | a=S"])


# ------------------------------------------------------------------------- Nav2

def test_recovery_node_retries_after_a_successful_recovery():
    """RecoveryNode: first child fails -> recovery -> first child again, up to number_of_retries times."""
    tree = f'<RecoveryNode number_of_retries="2">{stubs("a", "r")}</RecoveryNode>'
    check(tree, {"a": "FFS", "r": "S"}, ["1 SUCCESS | a=F r=S a=F r=S a=S"], oracle=False)
    check(tree, {"a": "F", "r": "S"}, ["1 FAILURE | a=F r=S a=F r=S a=F"], oracle=False)


def test_recovery_node_failing_or_skipped_recovery_fails():
    """RecoveryNode: a failing (or skipped) recovery child ends it with FAILURE at once."""
    check(f'<RecoveryNode number_of_retries="2">{stubs("a", "r")}</RecoveryNode>', {"a": "F", "r": "F"},
          ["1 FAILURE | a=F r=F"], oracle=False)
    check(f'<RecoveryNode>{stubs("a", "r")}</RecoveryNode>', {"a": "F", "r": "K"}, ["1 FAILURE | a=F r=K"],
          oracle=False)


def test_recovery_node_zero_retries_and_running_children():
    """RecoveryNode: 0 retries never runs the recovery; RUNNING children are resumed (default 1 retry)."""
    check(f'<RecoveryNode number_of_retries="0">{stubs("a", "r")}</RecoveryNode>', {"a": "F", "r": "S"},
          ["1 FAILURE | a=F"], oracle=False)
    check(f'<RecoveryNode>{stubs("a", "r")}</RecoveryNode>', {"a": "RFS", "r": "RS"},
          ["1 RUNNING | a=R", "2 RUNNING | a=F r=R", "3 SUCCESS | r=S a=S"], oracle=False)


def test_recovery_node_skipped_first_child_and_child_count():
    """RecoveryNode: a skipped first child makes it SKIPPED; other than 2 children throws at tick."""
    check(f'<RecoveryNode>{stubs("a", "r")}</RecoveryNode>', {"a": "K", "r": "K"},
          ["1 SKIPPED | a=K", "2 SKIPPED | a=K"], ticks=2, oracle=False)
    check(f'<RecoveryNode>{stubs("a", "r", "x")}</RecoveryNode>', {"a": "K", "r": "K", "x": "S"}, ["1 EXC"],
          oracle=False)


def test_pipeline_sequence_re_ticks_earlier_children():
    """PipelineSequence re-ticks the children before the running one; an earlier failure halts it."""
    check('<Sequence><Script code="n := 0"/><PipelineSequence><Script code="n += 1"/>'
          '<ScriptCondition code="n &lt; 3"/><Stub name="b"/></PipelineSequence></Sequence>', {"b": "R"},
          ["1 RUNNING | b=R", "2 RUNNING | b=R", "3 FAILURE | b:halt"], oracle=False)


def test_pipeline_sequence_advances_like_a_sequence():
    """PipelineSequence moves to the next child once the running one succeeds; all skipped -> SKIPPED."""
    check(f"<PipelineSequence>{ABC}</PipelineSequence>", {"a": "RS", "b": "RS", "c": "RS"},
          ["1 RUNNING | a=R", "2 RUNNING | a=S b=R", "3 RUNNING | b=S c=R", "4 SUCCESS | c=S"], oracle=False)
    check(f"<PipelineSequence>{stubs('a', 'b')}</PipelineSequence>", {"a": "K", "b": "K"},
          ["1 SKIPPED | a=K b=K", "2 SKIPPED | a=K b=K"], ticks=2, oracle=False)


def round_robin(attributes: str = "") -> str:
    return f"<KeepRunningUntilFailure><RoundRobin{attributes}>{ABC}</RoundRobin></KeepRunningUntilFailure>"


def test_round_robin_continues_after_the_last_succeeding_child():
    """RoundRobin remembers its position: after a success the next run starts at the following child."""
    check(round_robin(' wrap_around="true"'), {"a": "SF", "b": "FS", "c": "S"},
          ["1 RUNNING | a=S", "2 RUNNING | b=F c=S", "3 RUNNING | a=F b=S", "4 RUNNING | c=S"], ticks=4, oracle=False)


def test_round_robin_without_wrap_around_stops_after_the_last_child():
    """RoundRobin wrap_around=false (default): reaching past the last child ends with FAILURE, even on its success."""
    check(round_robin(), {"a": "S", "b": "FS", "c": "S"}, ["1 RUNNING | a=S", "2 FAILURE | b=F c=S"], oracle=False)


def test_round_robin_all_fail_or_skip():
    """RoundRobin: every child failing is FAILURE; every child skipped is SKIPPED; RUNNING is resumed."""
    check(f'<RoundRobin wrap_around="true">{ABC}</RoundRobin>', {"a": "F", "b": "F", "c": "F"},
          ["1 FAILURE | a=F b=F c=F"], oracle=False)
    check(f"<RoundRobin>{ABC}</RoundRobin>", {"a": "K", "b": "K", "c": "K"},
          ["1 SKIPPED | a=K b=K c=K", "2 SKIPPED | a=K b=K c=K"], ticks=2, oracle=False)
    check(f"<RoundRobin>{ABC}</RoundRobin>", {"a": "RF", "b": "RS", "c": "F"},
          ["1 RUNNING | a=R", "2 RUNNING | a=F b=R", "3 SUCCESS | b=S"], oracle=False)


def test_rate_controller_throttles_on_the_simulated_clock():
    """RateController hz=4 (250 ms), ticks every 50 ms: the child runs at 0, 250 and 500 ms; else RUNNING."""
    lines = ours('<PipelineSequence><RateController hz="4"><Stub name="a"/></RateController><Stub name="b"/>'
                 '</PipelineSequence>', {"a": "S", "b": "R"}, ticks=12, period_ms=50)
    assert [n for n, line in enumerate(lines, 1) if "a=S" in line] == [1, 6, 11]
    assert all(line.startswith(f"{n} RUNNING |") and line.endswith("b=R") for n, line in enumerate(lines, 1))


def test_rate_controller_keeps_ticking_a_running_child():
    """RateController always re-ticks a RUNNING child, whatever the rate."""
    check('<PipelineSequence><RateController hz="4"><Stub name="a"/></RateController><Stub name="b"/>'
          '</PipelineSequence>', {"a": "RRRS", "b": "R"},
          ["1 RUNNING | a=R", "2 RUNNING | a=R", "3 RUNNING | a=R", "4 RUNNING | a=S b=R"], ticks=4,
          oracle=False, period_ms=100)


def test_rate_controller_from_a_palette():
    """RateController and PipelineSequence also build from the mobile_base palette's models."""
    book = ScriptBook({"a": "S", "b": "R"})
    tree = build_tree_from_text(document('<PipelineSequence><RateController hz="4"><Stub name="a"/>'
                                         '</RateController><Stub name="b"/></PipelineSequence>'),
                                find_palette("mobile_base"), stubs=book.stubs())
    for _ in range(3):
        tree.tick_exactly_once()
        tree.advance(125)
    assert book.take_events() == ["a=S", "b=R", "b=R", "a=S", "b=R"]


def test_distance_controller_ticks_child_after_travelling_distance():
    """DistanceController distance=1.0 ticks its child first, then whenever the robot is 1 m from the last success."""
    tree, book = build('<PipelineSequence><DistanceController distance="1.0"><Stub name="a"/></DistanceController>'
                       '<Stub name="b"/></PipelineSequence>', {"a": "S", "b": "R"})
    position = [(0.0, 0.0)]
    tree.robot_position = lambda: position[0]
    steps = [((0.0, 0.0), ["a=S", "b=R"]), ((0.6, 0.0), ["b=R"]), ((0.6, 0.8), ["a=S", "b=R"]),
             ((0.0, 0.8), ["b=R"]), ((0.6, 1.4), ["b=R"]), ((0.6, 1.8), ["a=S", "b=R"])]
    for pos, events in steps:
        position[0] = pos
        assert tree.tick_exactly_once() is RUNNING
        assert book.take_events() == events, pos


def test_distance_controller_fails_without_a_pose():
    """DistanceController fails when no robot pose is available (Nav2's getCurrentPose failing)."""
    tree, book = build('<DistanceController distance="1.0"><Stub name="a"/></DistanceController>', {"a": "S"})
    assert tree.tick_exactly_once() is FAILURE
    assert book.take_events() == []


def test_single_trigger_ticks_child_once_while_active():
    """SingleTrigger ticks its child until it completes once; ticked again while active it is FAILURE."""
    check(f'<PipelineSequence><SingleTrigger><Stub name="a"/></SingleTrigger><Stub name="b"/></PipelineSequence>',
          {"a": "RS", "b": "R"}, ["1 RUNNING | a=R", "2 RUNNING | a=S b=R", "3 FAILURE | b:halt"], oracle=False)


def test_single_trigger_rearms_after_a_reset():
    """SingleTrigger re-arms when reset to IDLE (KeepRunningUntilFailure resets it after each success)."""
    check('<KeepRunningUntilFailure><SingleTrigger><Stub name="a"/></SingleTrigger></KeepRunningUntilFailure>',
          {"a": "S"}, ["1 RUNNING | a=S", "2 RUNNING | a=S", "3 RUNNING | a=S"], ticks=3, oracle=False)


# ----------------------------------------------------------------------- Skills

MOBILE = '<Sequence><DetectObject object="cup" location="{where}"/><MoveTo location="{where}"/></Sequence>'


def skill_registry(calls: list) -> SkillRegistry:
    registry = SkillRegistry()

    @registry.function("DetectObject")
    def detect(node):
        calls.append(("detect", node.get_input("object")))
        node.set_output("location", "kitchen")
        return SUCCESS

    @registry.skill("MoveTo")
    class MoveTo(Skill):
        def on_start(self, node):
            self.goal = node.get_input("location")
            self.steps = 0
            calls.append(("start", self.goal))
            return RUNNING

        def on_running(self, node):
            self.steps += 1
            calls.append(("running", self.steps))
            return SUCCESS if self.steps == 2 else RUNNING

        def on_halted(self, node):
            calls.append(("halted", self.goal))

    return registry


def test_skill_life_cycle_and_ports(mobile_base):
    """A palette leaf runs its skill: on_start once, on_running on later ticks, ports through the node."""
    calls: list = []
    tree = build_tree_from_text(document(MOBILE), mobile_base, skills=skill_registry(calls))
    statuses = [tree.tick_exactly_once() for _ in range(3)]
    assert statuses == [RUNNING, RUNNING, SUCCESS]
    assert calls == [("detect", "cup"), ("start", "kitchen"), ("running", 1), ("running", 2)]
    assert tree.blackboard.get("where") == "kitchen"


def test_skill_on_halted_when_interrupted(mobile_base):
    """A RUNNING skill gets on_halted when its parent halts it (and not when it is idle)."""
    calls: list = []
    tree = build_tree_from_text(document(MOBILE), mobile_base, skills=skill_registry(calls))
    tree.tick_exactly_once()
    tree.halt_tree()
    assert calls == [("detect", "cup"), ("start", "kitchen"), ("halted", "kitchen")]
    tree.halt_tree()
    assert calls[-1] == ("halted", "kitchen") and len(calls) == 3


def test_skill_instances_are_separate(mobile_base):
    """Each leaf instance gets its own skill object from the factory."""
    calls: list = []
    tree = build_tree_from_text(document('<Parallel success_count="-1"><MoveTo location="a"/><MoveTo location="b"/>'
                                         '</Parallel>'), mobile_base, skills=skill_registry(calls))
    assert tree.tick_exactly_once() is RUNNING
    assert tree.tick_exactly_once() is RUNNING
    assert tree.tick_exactly_once() is SUCCESS
    assert calls == [("start", "a"), ("start", "b"), ("running", 1), ("running", 1), ("running", 2), ("running", 2)]


def test_unknown_node_type_is_refused(mobile_base):
    """A node type neither built in, nor Nav2, nor in the palette is refused at build."""
    with pytest.raises(TreeBuildError, match="not recognized"):
        build_tree_from_text(document("<Teleport/>"), mobile_base)
    with pytest.raises(TreeBuildError, match="not recognized"):
        build_tree_from_text(document("<MoveTo location='x'/>"))


def test_palette_leaf_without_skill_is_refused(mobile_base):
    """A palette leaf with no registered skill is refused at build, naming the node."""
    with pytest.raises(TreeBuildError, match="'DetectObject' is in the palette but no skill implements it"):
        build_tree_from_text(document(MOBILE), mobile_base, skills=SkillRegistry())
