#!/usr/bin/env python3
"""A ``command:`` generator that answers with plausible wrong trees, to measure the benchmark itself.

It speaks the JSON contract of ``toolkit/generators/command.py``: one request on
stdin, ``{"candidates": [{"text": ...}]}`` on stdout. For task T and sample
S it returns mutant number ``S mod N`` of T's reference tree (the mutants
of :mod:`toolkit.bench.mutate`: a dropped or swapped step, a wrong parameter,
a removed fallback or retry, a trivial always-success tree). The mutant is
named in an XML comment so that a report shows which one a sample got.

Certify it like any generator; ``--k`` at least the largest mutant count (17)
gives every mutant at least one sample, and ``--no-er`` keeps the mutants as
they are::

    pytest conformance/ --generator "command:python examples/generators/mutant_generator.py" \\
        --k 17 --no-er -n 2 --report mutant-report
    python examples/generators/mutant_generator.py --summarize mutant-report/results.json

``--summarize`` counts each distinct (task, tree) once and prints the mutation
kill rate the suite measured: the share of mutants whose episodes fail. It
must equal ``btgen task check specs/tasks/*.yaml --mutants``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))


def answer(request: dict, tasks_dir: Path) -> dict:
    from toolkit.bench.mutate import mutants
    from toolkit.palette import find_palette
    from toolkit.sim.task import load_task
    from toolkit.sim.world import load_world

    task_file = tasks_dir / f"{request['task_id']}.yaml"
    if not task_file.is_file():
        return {"candidates": [], "error": f"no task file {task_file}"}
    task = load_task(task_file)
    palette = find_palette(task.palette).bind(load_world(task.world).bindings())
    found = mutants(task.reference_path().read_text(), palette)
    if not found:
        return {"candidates": [], "error": f"{task.id} has no mutants"}
    index = int(request.get("sample", 0)) % len(found)
    mutant = found[index]
    comment = f"<!-- mutant {index + 1}/{len(found)} ({mutant.kind}): {mutant.description} -->\n"
    return {"candidates": [{"text": comment + mutant.xml} for _ in range(max(1, int(request.get("n", 1))))]}


def summarize(results: Path) -> int:
    data = json.loads(results.read_text())
    distinct: dict[tuple[str, str], bool] = {}
    for attempt in data["attempts"]:
        if attempt.get("tree"):
            key = (attempt["task"], attempt["tree"])
            distinct[key] = distinct.get(key, False) or bool(attempt["success"])
    survivors = sorted(task for (task, _), survived in distinct.items() if survived)
    killed = len(distinct) - len(survivors)
    rate = killed / len(distinct) if distinct else 0.0
    tasks = len({task for task, _ in distinct})
    print(f"mutation kill rate: {killed}/{len(distinct)} = {rate:.1%} over {tasks} tasks")
    for task in sorted(set(survivors)):
        print(f"  {task}: {survivors.count(task)} mutant(s) survived")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks-dir", type=Path, default=REPO / "specs" / "tasks",
                        help="where the task YAML files are (default: the repository's specs/tasks)")
    parser.add_argument("--summarize", type=Path, metavar="RESULTS_JSON",
                        help="print the kill rate a conformance report measured instead of answering a request")
    args = parser.parse_args(argv)
    if args.summarize:
        return summarize(args.summarize)
    request = json.load(sys.stdin)
    json.dump(answer(request, args.tasks_dir), sys.stdout)
    print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
