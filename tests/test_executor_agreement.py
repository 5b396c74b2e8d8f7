"""Differential test: our executor and BT.CPP (behaviortreepy) tick random trees identically.

For each random tree (built-in controls and decorators over scripted leaves,
with script and blackboard nodes and pre/post-condition attributes), both
executors tick up to 12 times in ``tickExactlyOnce`` and in ``tickOnce``
mode; the per-tick root status and the ordered list of leaf ticks and halts
must be the same, and where BT.CPP throws we must throw at the same tick.
``BTGEN_EXEC_DIFF_EXAMPLES`` sets the number of trees (CI default 200).
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings

from toolkit.execute.oracle import run_scripted_btcpp
from toolkit.execute.ticktest import run_scripted
from toolkit.tree.parse import parse_document

from .treegen import scripted_trees

pytest.importorskip("behaviortreepy")

EXAMPLES = int(os.environ.get("BTGEN_EXEC_DIFF_EXAMPLES", "200"))
TICKS = 12


def _agree(xml: str, outcomes: dict, mode: str) -> None:
    ours = run_scripted(parse_document(xml), outcomes, TICKS, mode)
    if ours and ours[-1].livelock:
        # BT.CPP's tickOnce would spin forever here; compare the ticks before it.
        theirs = run_scripted_btcpp(xml, outcomes, len(ours) - 1, mode)
        assert [line.comparable() for line in ours[:-1]] == [line.comparable() for line in theirs]
        return
    theirs = run_scripted_btcpp(xml, outcomes, TICKS, mode)
    assert [line.comparable() for line in ours] == [line.comparable() for line in theirs], (
        "\n".join(["tree: " + xml, f"outcomes: {outcomes}", f"mode: {mode}", "ours:"]
                  + [line.render() for line in ours] + ["BT.CPP:"] + [line.render() for line in theirs]))


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scripted_trees(scripts=False))
def test_control_flow_agrees_with_btcpp(case):
    xml, outcomes = case
    for mode in ("exactly", "once"):
        _agree(xml, outcomes, mode)


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scripted_trees(scripts=True))
def test_scripts_and_blackboard_agree_with_btcpp(case):
    xml, outcomes = case
    for mode in ("exactly", "once"):
        _agree(xml, outcomes, mode)
