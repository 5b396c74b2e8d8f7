"""The tracing logger: transitions, failure records with absorption, summaries; real Nav2 trees."""

from __future__ import annotations

import io
import json

import pytest

from toolkit.builtins import is_builtin
from toolkit.execute.build import build_tree_from_text
from toolkit.execute.nodes.nav2 import NAV2
from toolkit.execute.scripted import ScriptBook
from toolkit.execute.status import FAILURE, RUNNING, SUCCESS
from toolkit.execute.ticktest import run_scripted
from toolkit.execute.trace import Tracer
from toolkit.tree.parse import parse_file

from .conftest import tree


def traced(xml: str, outcomes: dict, ticks: int = 10, period_ms: float = 0.0, blackboard=None):
    book = ScriptBook(outcomes)
    exec_tree = build_tree_from_text(xml, stubs=book.stubs(), blackboard=blackboard)
    out = io.StringIO()
    tracer = Tracer(exec_tree, jsonl=out)
    for _ in range(ticks):
        status = exec_tree.tick_exactly_once()
        if status in (SUCCESS, FAILURE):
            break
        exec_tree.advance(period_ms)
    summary = tracer.close()
    return tracer, summary, [json.loads(line) for line in out.getvalue().splitlines()]


def test_transitions_follow_bt_cpp_status_changes():
    tracer, summary, records = traced(tree('<Sequence><A name="a"/><B name="b"/></Sequence>'), {"a": "S", "b": "RS"})
    changes = [(r["path"], r["prev"], r["status"]) for r in records if r["type"] == "transition"]
    assert changes[:3] == [("Main/Sequence", "IDLE", "RUNNING"), ("Main/Sequence/A[a]", "IDLE", "SUCCESS"),
                           ("Main/Sequence/B[b]", "IDLE", "RUNNING")]
    # when the sequence finishes, children are reset before the sequence itself completes
    assert changes[-4:] == [("Main/Sequence/A[a]", "SUCCESS", "IDLE"), ("Main/Sequence/B[b]", "SUCCESS", "IDLE"),
                            ("Main/Sequence", "RUNNING", "SUCCESS"), ("Main/Sequence", "SUCCESS", "IDLE")]
    assert records[-1]["type"] == "summary" and summary.status == "SUCCESS" and summary.ticks == 2
    assert summary.transitions == len(changes)


def test_failure_absorbed_by_fallback_is_a_local_recovery():
    xml = tree('<Sequence><Fallback><IsOpen name="open"/><Push name="push"/></Fallback><Go name="go"/></Sequence>')
    tracer, summary, _ = traced(xml, {"open": "F", "push": "S", "go": "S"})
    [failure] = tracer.failures
    assert failure.name == "open" and failure.absorbed_by == "Main/Sequence/Fallback"
    assert failure.recovered and not failure.reached_root
    assert failure.ancestors == ["Main/Sequence", "Main/Sequence/Fallback"]
    assert summary.status == "SUCCESS" and summary.recovered_locally == 1 and summary.root_failure is None


def test_failure_reaching_the_root_is_named_in_the_summary():
    xml = tree('<Sequence><RetryUntilSuccessful num_attempts="2"><Go name="go"/></RetryUntilSuccessful>'
               '<Dock name="dock"/></Sequence>')
    tracer, summary, _ = traced(xml, {"go": "F", "dock": "S"})
    assert [f.name for f in tracer.failures] == ["go", "go"]
    first, second = tracer.failures
    assert first.absorber == "RetryUntilSuccessful" and first.recovered
    assert second.reached_root and second.absorbed_by is None
    assert summary.status == "FAILURE" and summary.root_failure["name"] == "go"


def test_inverter_absorbs_without_recovering_and_passing_failures_are_not_origins():
    xml = tree('<Sequence><Inverter><Seen name="seen"/></Inverter><Sequence><Act name="act"/></Sequence></Sequence>')
    tracer, summary, _ = traced(xml, {"seen": "F", "act": "F"})
    seen, act = tracer.failures
    assert seen.absorber == "Inverter" and not seen.recovered
    assert act.reached_root and len(tracer.failures) == 2    # the two Sequences only passed it on


def test_timeout_expiry_is_the_origin_of_its_failure():
    xml = tree('<Timeout msec="100"><Wait name="wait"/></Timeout>')
    tracer, summary, records = traced(xml, {"wait": "R"}, ticks=5, period_ms=60)
    [failure] = tracer.failures
    assert failure.node == "Timeout" and failure.reached_root and failure.tick == 3
    assert failure.ports == {"msec": 100}
    halted = [r for r in records if r["type"] == "transition" and r["path"].endswith("Wait[wait]")]
    assert halted[-1]["status"] == "IDLE" and halted[-1]["time_ms"] == 100.0


def test_failure_record_has_ports_and_blackboard():
    xml = tree('<Sequence><SetBlackboard output_key="goal" value="dock"/>'
               '<ScriptCondition code="goal == \'kitchen\'"/></Sequence>')
    tracer, summary, _ = traced(xml, {})
    [failure] = tracer.failures
    assert failure.node == "ScriptCondition"
    assert failure.ports["code"] == "goal == 'kitchen'"
    assert failure.blackboard == {"goal": "dock"}


def test_tick_error_is_kept_in_the_summary():
    xml = tree('<Parallel success_count="5"><A name="a"/></Parallel>')
    book = ScriptBook({"a": "R"})
    exec_tree = build_tree_from_text(xml, stubs=book.stubs())
    tracer = Tracer(exec_tree)
    with pytest.raises(Exception):
        exec_tree.tick_once()
    assert "threshold" in tracer.close().error


def test_every_nav2_tree_runs_with_scripted_leaves(nav2_dir):
    """All 16 shipped Nav2 trees build (Nav2 controls included) and tick deterministically."""
    ran = 0
    for path in sorted(nav2_dir.glob("*.xml")):
        if path.name in ("nav2_tree_nodes.xml", "application_example.xml"):
            continue
        document = parse_file(path)
        custom = [n for n, _ in document.walk() if not n.is_subtree and not is_builtin(n.type_id)
                  and n.type_id not in NAV2]
        for index, node in enumerate(custom):
            node.attributes["name"] = f"leaf{index}"
        outcomes = {f"leaf{i}": ("RS" if i % 3 else "FRS") for i in range(len(custom))}
        first = [line.render() for line in run_scripted(document, outcomes, 40, "once", period_ms=100)]
        again = [line.render() for line in run_scripted(document, outcomes, 40, "once", period_ms=100)]
        assert first == again, path.name
        assert not any(line.startswith("EXC") for line in first), (path.name, first[-1])
        ran += 1
    assert ran == 15
