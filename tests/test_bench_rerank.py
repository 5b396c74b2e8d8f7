"""benchmarks/bench_rerank.py on hand-made suite results: every rule picks from the prompt alone,
and the oracle counts a task when any candidate passes."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_rerank.py"


def tree(*locations: str) -> str:
    leaves = "".join(f'<MoveTo location="{v}"/>' for v in locations)
    return f'<root BTCPP_format="4"><BehaviorTree ID="MainTree"><Sequence>{leaves}</Sequence></BehaviorTree></root>'


def write(path: Path, attempts: list[tuple[str, str, bool]]) -> str:
    path.write_text(json.dumps({"attempts": [{"task": t, "tree": x, "success": ok} for t, x, ok in attempts]}))
    return str(path)


def test_rules_and_oracle(tmp_path, capsys):
    spec = importlib.util.spec_from_file_location("bench_rerank", BENCH)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    # nav-easy-01 names room 101, the meeting room and the kitchen, in that order
    short, full, reversed_ = tree("room_101"), tree("room_101", "meeting", "kitchen"), tree("kitchen", "meeting", "room_101")
    greedy = write(tmp_path / "zs.json", [("nav-easy-01", short, False), ("nav-easy-02", tree("dock"), False)])
    samples = write(tmp_path / "k.json", [("nav-easy-01", reversed_, False), ("nav-easy-01", full, True),
                                          ("nav-easy-01", full, True), ("nav-easy-02", tree("dock"), False)])
    assert bench.main([greedy, samples]) == 0
    table = {line.rsplit(None, 3)[0]: int(line.rsplit(None, 3)[1]) for line in capsys.readouterr().out.splitlines()[1:]}
    # named: the full tree and the reversed one tie, and the reversed one comes first; order breaks it
    assert table == {"greedy": 0, "named": 0, "named+order": 1, "most frequent": 1, "oracle": 1}
