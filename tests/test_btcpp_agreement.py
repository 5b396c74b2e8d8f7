"""Differential tests: the validator against real BehaviorTree.CPP (behaviortreepy).

behaviortreepy 0.1.4 wraps BT.CPP 4.8.2 (the newest on PyPI; 4.10 adds no new
load-time checks for the constructs generated here). Its simple-action
registration declares no ports, so the oracle trees use built-in controls and
decorators (whose ports BT.CPP declares) over port-less leaves ``A`` (action)
and ``C`` (condition).

Agreement means: whenever BT.CPP refuses to create the tree, the validator
reports an error; and whenever BT.CPP creates it, every error the validator
reports is one of its documented strict rules (a required port BT.CPP only
misses at tick time, a child count or Parallel threshold BT.CPP only checks at
tick time, a number BT.CPP parses by prefix, a duplicated tree ID).
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

behaviortreepy = pytest.importorskip("behaviortreepy")

from toolkit.verify.validator import ValidationOptions, validate_text  # noqa: E402

from .conftest import small_palette, tree  # noqa: E402

PALETTE = small_palette("palette: oracle\nnodes:\n  A: {kind: action}\n  C: {kind: condition}\n")
_FACTORIES: list = []  # BT.CPP trees must not outlive their factory


def btcpp_accepts(xml: str) -> tuple[bool, str]:
    factory = behaviortreepy.BehaviorTreeFactory()
    factory.register_simple_action("A", lambda node: behaviortreepy.NodeStatus.SUCCESS)
    factory.register_simple_condition("C", lambda node: behaviortreepy.NodeStatus.SUCCESS)
    _FACTORIES.append(factory)
    try:
        created = factory.create_tree_from_text(xml)
    except Exception as exc:  # BT.CPP raises RuntimeError/LogicError subclasses
        return False, str(exc)
    _FACTORIES.append(created)
    return True, ""


def ours(xml: str):
    return validate_text(xml, PALETTE, options=ValidationOptions(graph_checks=False))


#: (code, node types) that the validator rejects although BT.CPP creates the tree.
STRICT_ONLY = {
    "V103": {"Repeat", "RetryUntilSuccessful", "Timeout", "Delay", "Sleep", "Script", "ScriptCondition",
             "SetBlackboard", "UnsetBlackboard", "Precondition", "SkipUnlessUpdated", "WaitValueUpdate",
             "WasEntryUpdated", "LoopInt", "LoopDouble", "LoopString", "LoopBool"},
    "V105": {"IfThenElse", "WhileDoElse", "Switch2", "Switch3", "Switch4", "Switch5", "Switch6"},
    "V118": {"Parallel", "ParallelAll"},
    "V104": {"Repeat", "RetryUntilSuccessful", "Timeout", "Delay", "Sleep", "Parallel", "ParallelAll",
             # BT.CPP 4.8.2 does not convert NodeStatus literals at load time; the node fails at its first tick.
             "Precondition"},
}


def _strict_only(diagnostic) -> bool:
    allowed = STRICT_ONLY.get(diagnostic.code)
    if allowed is None:
        return False
    node_type = diagnostic.path.rsplit("/", 1)[-1].split("[")[0] if diagnostic.path else ""
    return node_type in allowed


@pytest.mark.parametrize("xml", [
    tree('<Sequence><A/><C/></Sequence>'),
    tree('<Sequence><A/><Z/></Sequence>'),
    tree('<Sequence foo="1"><A/></Sequence>'),
    tree('<Sequence><A foo="1"/></Sequence>'),
    tree('<Repeat num_cycles="abc"><A/></Repeat>'),
    tree('<Inverter><A/><A/></Inverter>'),
    tree('<Inverter/>'),
    tree('<A><C/></A>'),
    tree('<RunOnce then_skip="yes"><A/></RunOnce>'),
    tree('<Sleep msec="-5"/>'),
    tree('<A ID="x"/>'),
    tree('<Action ID="A"/>'),
    tree('<SubTree ID="Missing"/>'),
    tree('<Precondition if="x" else="MAYBE"><A/></Precondition>'),
    '<root BTCPP_format="4"><BehaviorTree ID="M"><A/></BehaviorTree><BehaviorTree ID="N"><A/></BehaviorTree></root>',
    '<root BTCPP_format="4"><BehaviorTree><A/></BehaviorTree><BehaviorTree ID="N"><A/></BehaviorTree></root>',
    '<root BTCPP_format="4"><BehaviorTree><A/></BehaviorTree><TreeNodesModel/></root>',
    '<root BTCPP_format="4"><BehaviorTree ID="M"><A/><A/></BehaviorTree></root>',
    '<root><BehaviorTree ID="M"><A/></BehaviorTree></root>',
    '<root BTCPP_format="4" main_tree_to_execute="M"><BehaviorTree ID="M"><SubTree ID="N" _autoremap="maybe"/>'
    '</BehaviorTree><BehaviorTree ID="N"><A/></BehaviorTree></root>',
], ids=lambda x: x[40:90])
def test_known_cases_agree_with_btcpp(xml):
    accepted, reason = btcpp_accepts(xml)
    report = ours(xml)
    if not accepted:
        assert not report.valid, f"BT.CPP refuses ({reason}) but the validator accepts"
    else:
        assert all(_strict_only(d) for d in report.errors), [d.format() for d in report.errors]


# ---------------------------------------------------------------- random trees
_CONTROLS = ["Sequence", "Fallback", "ReactiveSequence", "ReactiveFallback", "SequenceWithMemory",
             "AsyncSequence", "Parallel", "ParallelAll", "IfThenElse", "WhileDoElse", "Switch2"]
# TryCatch is left out: it arrived in BT.CPP 4.9, after the 4.8.2 that behaviortreepy wraps.
_DECORATORS = ["Inverter", "ForceSuccess", "ForceFailure", "KeepRunningUntilFailure", "Repeat",
               "RetryUntilSuccessful", "RunOnce", "Timeout", "Delay"]
_LEAVES = ["A", "C", "AlwaysSuccess", "AlwaysFailure", "Sleep"]
_PORT_VALUES = {
    "num_cycles": ["3", "-1", "x", "2.5x", "{n}"], "num_attempts": ["2", "abc", "{n}"],
    "msec": ["100", "-5", "{t}", "1e3"], "delay_msec": ["10", "oops"], "then_skip": ["true", "0", "yes"],
    "success_count": ["1", "-1", "5", "many"], "failure_count": ["1", "-2", "7"], "max_failures": ["1", "9", "z"],
    "variable": ["{v}", "a"], "case_1": ["a"], "case_2": ["b"],
}
_PORTS = {"Repeat": ["num_cycles"], "RetryUntilSuccessful": ["num_attempts"], "Timeout": ["msec"],
          "Delay": ["delay_msec"], "RunOnce": ["then_skip"], "Parallel": ["success_count", "failure_count"],
          "ParallelAll": ["max_failures"], "Switch2": ["variable", "case_1", "case_2"], "Sleep": ["msec"]}


@st.composite
def nodes(draw, depth=0):
    if depth >= 3 or draw(st.integers(0, 2)) == 0:
        tag = draw(st.sampled_from(_LEAVES + (["Unknown"] if draw(st.integers(0, 15)) == 0 else [])))
        children = [] if draw(st.integers(0, 12)) else ["<A/>"]
    elif draw(st.booleans()):
        tag = draw(st.sampled_from(_DECORATORS))
        count = draw(st.sampled_from([1, 1, 1, 1, 0, 2]))
        children = [draw(nodes(depth + 1)) for _ in range(count)]
    else:
        tag = draw(st.sampled_from(_CONTROLS))
        count = draw(st.integers(0, 4)) if draw(st.integers(0, 5)) == 0 else draw(st.integers(1, 4))
        children = [draw(nodes(depth + 1)) for _ in range(count)]
    attrs = []
    for port in _PORTS.get(tag, []):
        if draw(st.integers(0, 3)):
            attrs.append(f'{port}="{draw(st.sampled_from(_PORT_VALUES[port]))}"')
    if draw(st.integers(0, 20)) == 0:
        attrs.append('bogus="1"')
    if draw(st.integers(0, 6)) == 0:
        attrs.append('name="n"')
    head = " ".join([tag] + attrs)
    return f"<{head}>{''.join(children)}</{tag}>" if children else f"<{head}/>"


#: CI runs a fixed budget; `BTGEN_DIFF_EXAMPLES=5000 pytest tests/test_btcpp_agreement.py` runs a long campaign.
EXAMPLES = int(os.environ.get("BTGEN_DIFF_EXAMPLES", "250"))


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(nodes())
def test_random_trees_agree_with_btcpp(node_xml):
    xml = tree(node_xml)
    accepted, reason = btcpp_accepts(xml)
    report = ours(xml)
    if not accepted:
        assert not report.valid, f"BT.CPP refuses ({reason}) but the validator accepts:\n{xml}"
    else:
        unexplained = [d.format() for d in report.errors if not _strict_only(d)]
        assert not unexplained, f"BT.CPP accepts but the validator reports:\n{unexplained}\n{xml}"
