"""``btgen task check``: validate task files and run their reference trees."""

from __future__ import annotations

import argparse
import json
import os

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "task",
        help="check benchmark task files",
        description="Check each task file: its keys, its world and palette, that the action list names palette "
                    "nodes, that initial state, faults and goal are understood by the world (with file and line), "
                    "that the reference tree validates against the offered actions and meets the structural "
                    "requirements, and that it succeeds in every scenario. --mutants also runs the plausible wrong "
                    "trees and reports how many the task rejects. Exit 0 when every task passes, 1 otherwise, 2 "
                    "when a file cannot be read.",
        epilog=examples("btgen task check specs/tasks/nav-medium-01.yaml",
                        "btgen task check specs/tasks/*.yaml --mutants"),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    check = sub.add_parser("check", help="validate tasks and run their reference trees")
    check.add_argument("tasks", nargs="+", metavar="TASK.yaml")
    check.add_argument("--mutants", action="store_true", help="also report the kill rate of plausible wrong trees")
    check.add_argument("--format", choices=("text", "json"), default="text")
    check.set_defaults(func=run)


def check_task(task) -> list[str]:
    """Problems of one loaded task (empty when it is sound), without running its reference."""
    from ..bench.structure import check_structure
    from ..palette import find_palette
    from ..sim.base import SimError
    from ..sim.goals import evaluate_goal
    from ..sim.world import load_world
    from ..tree.parse import parse_file
    from ..verify.validator import ValidationOptions, validate_text

    problems = []
    world = load_world(task.world)
    if world.domain != task.domain:
        problems.append(f"domain {task.domain!r} but world {task.world!r} is {world.domain}")
    palette = find_palette(task.palette).bind(world.bindings())
    for action in task.actions:
        if palette.get(action) is None:
            problems.append(f"action {action!r} is not in palette {task.palette!r}")
    for scenario in task.scenarios():
        try:
            sim = world.simulation(scenario["initial"], scenario["faults"], 0)
            evaluate_goal(scenario["goal"], sim)
        except SimError as exc:
            problems.append(f"scenario {scenario['name']}: {exc}")
    path = task.reference_path()
    if path is None or not path.is_file():
        problems.append("no reference tree")
        return problems
    report = validate_text(path.read_text(encoding="utf-8"), palette,
                           options=ValidationOptions(actions=set(task.actions)))
    problems += [f"reference: {d.code} {d.message}" for d in report.errors]
    if report.valid:
        for check in check_structure(parse_file(path), task.structure):
            if not check.ok:
                problems.append(f"reference misses a structural requirement: {check.message}")
    return problems


def run(args) -> int:
    os.environ.setdefault("MUJOCO_GL", "osmesa")
    from ..bench.run import run_task
    from ..sim.task import load_task

    failed = 0
    results = []
    for file in args.tasks:
        task = load_task(file)
        problems = check_task(task)
        entry = {"task": task.id, "file": file, "problems": problems}
        if not problems:
            outcome = run_task(task.reference_path().read_text(encoding="utf-8"), task)
            entry["reference"] = {"success": outcome.success, "scenarios": {
                name: {"success": e.success, "outcome": e.outcome, "sim_seconds": e.sim_seconds}
                for name, e in zip(outcome.scenarios, outcome.episodes)}}
            if not outcome.success:
                problems.append(f"the reference tree fails in: {', '.join(outcome.failed_scenarios)}")
            if args.mutants and outcome.success:
                from ..bench.killrate import kill_report

                report = kill_report(task)
                entry["mutants"] = {"killed": len(report.killed), "total": report.total,
                                    "survived": [m.description for m in report.survived]}
        failed += bool(problems)
        results.append(entry)
        if args.format == "text":
            verdict = "ok" if not problems else "FAILED"
            line = f"{file}: {verdict}"
            if "reference" in entry:
                line += " (" + ", ".join(f"{n} {'ok' if s['success'] else s['outcome']} {s['sim_seconds']:.1f}s"
                                         for n, s in entry["reference"]["scenarios"].items()) + ")"
            if "mutants" in entry:
                m = entry["mutants"]
                line += f"; mutants killed {m['killed']}/{m['total']}"
                line += "".join(f"\n  survived: {d}" for d in m["survived"])
            print(line + "".join(f"\n  {p}" for p in problems), flush=True)
    if args.format == "json":
        print(json.dumps(results, indent=2))
    return 1 if failed else 0
