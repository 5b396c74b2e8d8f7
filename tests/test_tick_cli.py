"""``btgen tick``: the output format, errors, modes, and agreement with BT.CPP on real trees."""

from __future__ import annotations

import json

import pytest

from toolkit.cli import main
from toolkit.execute.oracle import run_scripted_btcpp
from toolkit.execute.ticktest import run_scripted
from toolkit.tree.parse import parse_file

from .conftest import REPO, corpus, tree

EXAMPLE = REPO / "examples" / "tick" / "open_door.xml"
OUTCOMES = REPO / "examples" / "tick" / "outcomes.json"


def tick(capsys, *argv: str) -> tuple[int, list[str], str]:
    code = main(["tick", *map(str, argv)])
    out, err = capsys.readouterr()
    return code, out.splitlines(), err


def write(tmp_path, name: str, text: str):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_example_prints_one_line_per_tick(capsys):
    """The README example: ticks, scripted letters in order, stop at SUCCESS."""
    code, lines, err = tick(capsys, EXAMPLE, "--script", OUTCOMES, "--ticks", 10)
    assert code == 0 and err == ""
    assert lines == ["1 RUNNING | door_open=F open_door=R",
                     "2 RUNNING | open_door=F open_door=R",
                     "3 RUNNING | open_door=S go=R",
                     "4 RUNNING | go=R",
                     "5 SUCCESS | go=S"]


def test_stops_after_n_ticks_and_lists_halts(capsys, tmp_path):
    """A ReactiveSequence whose condition fails halts the running action: name:halt."""
    xml = write(tmp_path, "t.xml", tree('<ReactiveSequence><C name="ok"/><A name="act"/></ReactiveSequence>'))
    script = write(tmp_path, "o.json", json.dumps({"ok": "SSF", "act": "R"}))
    code, lines, _ = tick(capsys, xml, "--script", script, "--ticks", 2)
    assert code == 0
    assert lines == ["1 RUNNING | ok=S act=R", "2 RUNNING | ok=S act=R"]
    code, lines, _ = tick(capsys, xml, "--script", script, "--ticks", 5)
    assert lines[-1] == "3 FAILURE | ok=F act:halt"


def test_invalid_parallel_threshold_prints_exc_and_exits_1(capsys, tmp_path):
    xml = write(tmp_path, "t.xml", tree('<Parallel success_count="3"><A name="a"/><B name="b"/></Parallel>'))
    script = write(tmp_path, "o.json", '{"a": "R", "b": "S"}')
    code, lines, _ = tick(capsys, xml, "--script", script)
    assert code == 1
    assert len(lines) == 1 and lines[0].startswith("EXC ") and "threshold" in lines[0]


def test_unknown_unscripted_node_is_a_load_error(capsys, tmp_path):
    xml = write(tmp_path, "t.xml", tree('<Sequence><A name="a"/><Mystery/></Sequence>'))
    script = write(tmp_path, "o.json", '{"a": "S"}')
    code, lines, _ = tick(capsys, xml, "--script", script)
    assert code == 1 and lines[0].startswith("EXC ") and "Mystery" in lines[0]


def test_bad_outcomes_are_diagnostics_not_tracebacks(capsys, tmp_path):
    xml = write(tmp_path, "t.xml", tree('<A name="a"/>'))
    for text, needle in (('{"a": "SX"}', "'X'"), ("[1, 2]", "JSON object"), ("{oops", "not valid JSON"),
                         ('{"a": ""}', "non-empty")):
        script = write(tmp_path, "o.json", text)
        code, lines, err = tick(capsys, xml, "--script", script)
        assert code == 2 and "T001" in err and needle in err and "Traceback" not in err
    code, _, err = tick(capsys, xml, "--script", tmp_path / "missing.json")
    assert code == 2 and "X006" in err


def test_unused_script_name_warns(capsys, tmp_path):
    xml = write(tmp_path, "t.xml", tree('<A name="a"/>'))
    script = write(tmp_path, "o.json", '{"a": "S", "typo": "F"}')
    code, lines, err = tick(capsys, xml, "--script", script)
    assert code == 0 and lines == ["1 SUCCESS | a=S"] and "T002" in err and "typo" in err


def test_modes_differ_where_bt_cpp_yields(capsys, tmp_path):
    """SequenceWithMemory yields after an instant child in exactly mode; tickOnce re-ticks at once."""
    xml = write(tmp_path, "t.xml", tree('<SequenceWithMemory><A name="a"/><B name="b"/></SequenceWithMemory>'))
    script = write(tmp_path, "o.json", '{"a": "S", "b": "S"}')
    _, exactly, _ = tick(capsys, xml, "--script", script, "--mode", "exactly")
    _, once, _ = tick(capsys, xml, "--script", script, "--mode", "once")
    assert exactly == ["1 RUNNING | a=S", "2 SUCCESS | b=S"]
    assert once == ["1 SUCCESS | a=S b=S"]


def test_trace_and_btlog_files(capsys, tmp_path):
    pytest.importorskip("toolkit.execute.btlog")
    trace, log = tmp_path / "run.jsonl", tmp_path / "run.btlog"
    code, lines, _ = tick(capsys, EXAMPLE, "--script", OUTCOMES, "--trace", trace, "--btlog", log)
    assert code == 0
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    assert records[-1]["type"] == "summary" and records[-1]["status"] == "SUCCESS"
    failures = [r for r in records if r["type"] == "failure"]
    assert [f["name"] for f in failures] == ["door_open", "open_door"]
    assert all(f["recovered"] for f in failures)
    from toolkit.execute.btlog import read_btlog

    replay = read_btlog(log)
    assert len(replay.transitions) == sum(1 for r in records if r["type"] == "transition")


@pytest.mark.parametrize("mode", ["exactly", "once"])
def test_nav2_shipped_trees_agree_with_btcpp(nav2_dir, mode):
    """Real Nav2 trees with every leaf scripted (Nav2's own controls cannot load in BT.CPP's bindings)."""
    pytest.importorskip("behaviortreepy")
    from toolkit.execute.oracle import NOT_IN_ORACLE
    from toolkit.execute.nodes.nav2 import NAV2

    compared = 0
    for path in sorted(nav2_dir.glob("*.xml")):
        if path.name == "nav2_tree_nodes.xml":
            continue
        document = parse_file(path)
        nodes = [node for node, _ in document.walk()]
        if any(n.type_id in NAV2 or n.type_id in NOT_IN_ORACLE for n in nodes):
            continue
        leaves = [n for n in nodes if not n.children and not n.is_subtree and n.type_id not in
                  ("AlwaysSuccess", "AlwaysFailure")]
        for index, leaf in enumerate(leaves):
            leaf.attributes["name"] = f"leaf{index}"
        outcomes = {f"leaf{i}": "RSFKRF"[i % 6:] + "S" for i in range(len(leaves))}
        ours = run_scripted(document, outcomes, 15, mode)
        theirs = run_scripted_btcpp(document, outcomes, 15, mode)
        assert [l.comparable() for l in ours] == [l.comparable() for l in theirs], path.name
        compared += 1
    assert compared >= 1


def test_reactive_sequence_with_two_async_sequences_is_refused_like_btcpp():
    """Regression (found by the differential run): BT.CPP refuses this at load time."""
    from toolkit.execute.oracle import available
    from toolkit.tree.parse import parse_document

    xml = tree('<ReactiveSequence><AsyncSequence><A name="a"/></AsyncSequence>'
               '<AsyncSequence><B name="b"/></AsyncSequence></ReactiveSequence>')
    ours = run_scripted(parse_document(xml), {"a": "S", "b": "S"}, 3)
    assert ours[0].error is not None and "async" in ours[0].error
    if available():
        assert [l.comparable() for l in run_scripted_btcpp(xml, {"a": "S", "b": "S"}, 3)] == [("EXC", 0)]
