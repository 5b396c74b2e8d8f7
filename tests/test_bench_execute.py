"""Smoke test of benchmarks/bench_execute.py: its quick mode runs and the engines agree (no timing assertions)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_execute.py"


def load_bench():
    name = "bench_execute"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, BENCH)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up while the class is created
    spec.loader.exec_module(module)
    return module


def test_quick_run_agrees_and_ticks():
    bench = load_bench()
    results = bench.run_benchmark(["nav"], quick=True)
    entry = results["trees"]["nav"]
    assert entry["agree"], entry["warnings"]
    assert results["all_agree"]
    engines, missing = bench.available_engines()
    assert set(entry["engines"]) == set(engines)
    for key, timing in entry["engines"].items():
        assert timing["ticks_per_s"] > 0, key
    # the check saw the tree finish as well as run
    assert entry["check_root_statuses"]["RUNNING"] and entry["check_root_statuses"]["SUCCESS"]
