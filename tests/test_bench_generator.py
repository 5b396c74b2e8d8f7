"""benchmarks/bench_generator.py on one real task: the speculate variants write the same tree, and a
malformed variant is refused with a message, not a traceback."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_generator.py"


def load_bench():
    spec = importlib.util.spec_from_file_location("bench_generator", BENCH)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench


def test_parse_variant():
    bench = load_bench()
    assert bench.parse_variant("default:") == ("default", {})
    assert bench.parse_variant("fast:speculate=4, ground=false") == ("fast", {"speculate": "4", "ground": "false"})
    for bad in ("speculate=4", ":speculate=4", "x:speculate"):
        with pytest.raises(SystemExit, match="bench_generator"):
            bench.parse_variant(bad)


def test_drafts_change_no_tree(tmp_path, capsys):
    bench = load_bench()
    out = tmp_path / "bench.json"
    code = bench.main(["--tasks", "nav-easy-01", "--threads", "1", "--variant", "drafts:speculate=8",
                       "--variant", "plain:speculate=0", "--json", str(out)])
    assert code == 0
    table = json.loads(out.read_text())["variants"]
    assert table["plain"]["trees_differ"] == 0 and table["plain"]["median_vs_first"] > 0
    assert table["drafts"]["tokens_per_s"] > 0
    assert "[1/1] nav-easy-01" in capsys.readouterr().out


def test_unknown_task_pattern_option_or_variant():
    bench = load_bench()
    with pytest.raises(SystemExit, match="matches no task"):
        bench.main(["--tasks", "no-such-task-*"])
    with pytest.raises(SystemExit, match="unknown btgenbot2 options: warp"):
        bench.main(["--tasks", "nav-easy-01", "--variant", "x:warp=9"])
    with pytest.raises(SystemExit, match="names no variant"):
        bench.main(["--tasks", "nav-easy-01", "--variant", "a:", "--different", "b"])
