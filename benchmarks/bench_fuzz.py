"""Robustness of the reference trees under single-fault plans (``btgen fuzz`` on each task).

For each task (the 16 hard ones by default) the reference tree is run once per
scenario without faults, then once per single-fault plan of its fault space
(:mod:`toolkit.verify.fuzz`): each primitive it invokes failing, hanging or
dropping its outputs on one of its first ``--invocations`` invocations, and each
world fault that applies. A plan survives when the tree still succeeds in every
scenario. ``--er`` runs the same plans again with the runtime validator attached
(at most 2 repairs per episode); its generator is ``--generator SPEC``, by
default ``retrieval``, whose repair is the project's non-LLM baseline: the
failing node again under ``RetryUntilSuccessful num_attempts=3``. Usage::

    python benchmarks/bench_fuzz.py [--tasks nav-hard-01 manip-hard-01] [--max-plans 40] [--er]
                                    [--limit-scale 1] [--json OUT.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "osmesa")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from toolkit.sim.task import load_task, tasks_dir  # noqa: E402
from toolkit.verify.fuzz import Fuzzer, make_repairer_factory  # noqa: E402


def bench_task(task_id: str, args, factory) -> dict:
    task = load_task(tasks_dir() / f"{task_id}.yaml")
    started = time.perf_counter()
    fuzzer = Fuzzer(task.reference_path().read_text(), task, seed=args.seed, invocations=args.invocations,
                    repairer_factory=factory, limit_scale=args.limit_scale)
    plain = fuzzer.robustness(args.max_plans)
    row = {"task": task_id, "scenarios": len(fuzzer.space.scenarios), "passing": len(fuzzer.space.passing),
           "space": len(fuzzer.space.single_faults()), "plans": plain.plans, "survived": plain.survived,
           "fraction": plain.fraction, "exhaustive": plain.exhaustive,
           "failing": [o.to_json()["describe"] for o in plain.failing]}
    if factory is not None:
        er = fuzzer.robustness(args.max_plans, er=True)
        row.update(er_survived=er.survived, er_fraction=er.fraction, repairs=er.repairs,
                   accepted=sum(1 for o in er.outcomes for e in o.episodes for r in e.get("repairs", ())
                                if r.get("accepted")),
                   er_rescued=[o.to_json()["describe"] for o, p in zip(er.outcomes, plain.outcomes)
                               if o.survived and not p.survived])
    row["episodes"] = fuzzer.episodes_run
    row["wall_s"] = round(time.perf_counter() - started, 1)
    return row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="*", help="task ids (default: every *-hard-* task)")
    parser.add_argument("--max-plans", type=int, default=40)
    parser.add_argument("--invocations", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--limit-scale", type=float, default=1.0)
    parser.add_argument("--er", action="store_true", help="also with the runtime validator")
    parser.add_argument("--generator", default="retrieval", help="generator SPEC for --er (default: retrieval)")
    parser.add_argument("--json", metavar="OUT.json", help="also write the rows as JSON")
    parser.add_argument("--stall", type=float, metavar="SECONDS",
                        help="with --er: the runtime validator's stall watchdog (default off)")
    args = parser.parse_args()
    tasks = args.tasks or sorted(p.stem for p in tasks_dir().glob("*-hard-*.yaml"))
    factory = None
    if args.er:
        factory = make_repairer_factory(args.generator, stall_s=args.stall)
    print(f"# bench_fuzz: {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"max_plans={args.max_plans}, invocations={args.invocations}, seed={args.seed}, "
          f"limit_scale={args.limit_scale:g}, er={args.generator if args.er else 'off'}, stall={args.stall}")
    head = f"{'task':<15} {'plans':>5} {'survived':>8} {'fraction':>8}"
    if args.er:
        head += f" {'er surv':>7} {'er frac':>7} {'repairs':>7}"
    head += f" {'episodes':>8} {'wall s':>7}"
    print(head, flush=True)
    rows = []
    for task_id in tasks:
        row = bench_task(task_id, args, factory)
        rows.append(row)
        line = f"{task_id:<15} {row['plans']:>5} {row['survived']:>8} {row['fraction']:>8.2f}"
        if args.er:
            line += f" {row['er_survived']:>7} {row['er_fraction']:>7.2f} {row['repairs']:>7}"
        line += f" {row['episodes']:>8} {row['wall_s']:>7.1f}"
        print(line + ("" if row["exhaustive"] else "  (sampled)"), flush=True)
    plans = sum(r["plans"] for r in rows)
    survived = sum(r["survived"] for r in rows)
    total = f"{'all':<15} {plans:>5} {survived:>8} {survived / plans if plans else 0:>8.2f}"
    if args.er:
        er = sum(r["er_survived"] for r in rows)
        total += f" {er:>7} {er / plans if plans else 0:>7.2f} {sum(r['repairs'] for r in rows):>7}"
    total += f" {sum(r['episodes'] for r in rows):>8} {sum(r['wall_s'] for r in rows):>7.1f}"
    print(total)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
