"""``btgen fuzz``: inject faults into a tree's episodes and report what it survives."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "fuzz",
        help="inject skill and world faults into a tree's episodes; report its robustness",
        description="Run TREE on the task once per scenario without faults, to learn which primitives it "
                    "invokes and how often, then once per single-fault plan: one invocation of one primitive "
                    "fails, hangs (RUNNING until halted) or skips or clears its output ports, or one fault of "
                    "the world's own vocabulary (a blocked corridor, a closed or jammed door, a planner "
                    "failure, a sensor miss, a grasp slip...). A plan survives when the tree still succeeds in "
                    "every scenario it solves unfaulted. Prints the robustness (survived/total single-fault "
                    "plans; enumerated when there are at most --max-plans, else sampled with --seed), every "
                    "failing single-fault plan, and the smallest plan a Hypothesis search finds among faults "
                    "that each survive alone (shrunk). --er repeats the plans with the runtime validator "
                    "repairing failures that reach the root. Exit 0 (it is a report), 2 on usage errors or a "
                    "tree that cannot run on the task.",
        epilog=examples(
            "btgen fuzz specs/tasks/reference/nav-medium-01.xml --task nav-medium-01",
            "btgen fuzz tree.xml --task specs/tasks/manip-hard-01.yaml --max-examples 10 --format json",
            "btgen fuzz tree.xml --task nav-hard-01 --er --generator openai:qwen2.5-coder-7b --limit-scale 2",
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("tree", metavar="TREE", help="BT.CPP v4 XML file")
    parser.add_argument("--task", "-t", required=True, metavar="TASK", help="task spec (file or shipped id)")
    parser.add_argument("--max-examples", type=int, default=20, metavar="N",
                        help="plans the Hypothesis search draws (default 20; 0 skips the search)")
    parser.add_argument("--max-plans", type=int, default=60, metavar="M",
                        help="single-fault plans to run; a larger space is sampled (default 60)")
    parser.add_argument("--invocations", type=int, default=2, metavar="K",
                        help="skill faults on each primitive's first K invocations (default 2)")
    parser.add_argument("--seed", type=int, default=0, help="episode seed, sampling and search seed (default 0)")
    parser.add_argument("--scenario", action="append", metavar="NAME",
                        help="only this scenario of the task (repeatable; default all)")
    parser.add_argument("--limit-scale", type=float, default=1.0, metavar="X",
                        help="multiply each scenario's time and tick limits by X in faulted episodes (default 1)")
    parser.add_argument("--er", action="store_true", help="also run the plans with the runtime validator")
    parser.add_argument("--generator", metavar="SPEC", help="the generator the runtime validator asks (with --er)")
    parser.add_argument("--generator-option", action="append", default=[], metavar="KEY=VALUE",
                        help="passed to the generator (repeatable)")
    parser.add_argument("--max-repairs", type=int, default=2, help="repairs per episode with --er (default 2)")
    parser.add_argument("--stall", type=float, metavar="SECONDS",
                        help="with --er: abandon a leaf RUNNING longer than this (simulated s) as a failure, so hangs "
                             "are repaired too; set it above the longest legitimate action (default: off)")
    parser.add_argument("--format", choices=("text", "json"), default="text")
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress lines on stderr")
    parser.set_defaults(func=run)


def _usage(message: str):
    from ..errors import BtgenError, error

    return BtgenError(error("F003", message))


def run(args) -> int:
    os.environ.setdefault("MUJOCO_GL", "osmesa")
    os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
    from ..errors import BtgenError, error
    from ..sim.task import load_task
    from ..verify.fuzz import Fuzzer, make_repairer_factory

    if args.max_examples < 0 or args.max_plans < 1 or args.invocations < 1 or args.max_repairs < 1:
        raise _usage("--max-examples must be >= 0; --max-plans, --invocations and --max-repairs >= 1")
    if args.stall is not None and not args.stall > 0:
        raise _usage("--stall must be a positive number of seconds")
    if not args.limit_scale > 0:
        raise _usage("--limit-scale must be a positive number")
    if args.er and not args.generator:
        raise _usage("--er needs --generator SPEC: the generator the runtime validator asks for subtrees")
    if args.generator and not args.er:
        raise _usage("--generator is only used with --er")
    options = {}
    for item in args.generator_option:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise _usage(f"--generator-option takes KEY=VALUE, not {item!r}")
        options[key] = value
    task = load_task(args.task)
    scenarios = task.scenarios()
    if args.scenario:
        known = {s["name"] for s in scenarios}
        unknown = [name for name in args.scenario if name not in known]
        if unknown:
            raise _usage(f"task {task.id} has no scenario {unknown[0]!r} (scenarios: {', '.join(sorted(known))})")
        scenarios = [s for s in scenarios if s["name"] in args.scenario]
    try:
        text = Path(args.tree).read_text(encoding="utf-8")
    except OSError as exc:
        raise BtgenError(error("X006", f"cannot read {args.tree}: {exc.strerror or exc}", file=args.tree)) from None
    factory = make_repairer_factory(args.generator, max_repairs=args.max_repairs, options=options,
                                    stall_s=args.stall) if args.er else None
    progress = None if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
    fuzzer = Fuzzer(text, task, seed=args.seed, invocations=args.invocations, scenarios=scenarios,
                    repairer_factory=factory, progress=progress, limit_scale=args.limit_scale)
    space = fuzzer.space
    report = {"tree": args.tree, "task": task.id, "seed": args.seed, "limit_scale": args.limit_scale,
              "scenarios": [s["name"] for s in scenarios], "passing_scenarios": [s["name"] for s in space.passing],
              "baseline": space.baseline, "space": space.to_json(), "robustness": None, "er": None,
              "failing_plans": [], "search": None}
    if space.passing:
        plain = fuzzer.robustness(args.max_plans)
        report["robustness"] = plain.to_json()
        report["failing_plans"] = [o.to_json() for o in plain.failing]
        if args.er:
            er = fuzzer.robustness(args.max_plans, er=True)
            report["er"] = er.to_json()
            report["er"]["rescued"] = [o.to_json()["describe"] for o, p in zip(er.outcomes, plain.outcomes)
                                       if o.survived and not p.survived]
        search = {"max_examples": args.max_examples, "seed": args.seed, "excluded": len(plain.failing),
                  "found": None}
        if args.max_examples:
            known = [o.plan[0] for o in plain.failing]
            found = fuzzer.minimal_failing_plan(max_examples=args.max_examples, exclude=known)
            search["found"] = found.to_json() if found is not None else None
        report["search"] = search
    report["episodes"] = fuzzer.episodes_run
    if args.format == "json":
        print(json.dumps(report, indent=2, default=str))
    else:
        print(_text(report))
    return 0


def _fraction(block: dict) -> str:
    fraction = block["fraction"]
    share = f"{fraction:.2f}" if fraction is not None else "n/a"
    how = "all enumerated" if block["exhaustive"] else "sampled"
    return f"{block['survived']}/{block['plans']} single-fault plans survived ({share}; {how})"


def _episode_line(episode: dict) -> str:
    line = f"{episode['scenario']}: {episode['outcome']}"
    if episode["outcome"] == "finished" and not episode["goal_satisfied"]:
        line += " (root SUCCESS, goal not met)"
    failure = episode.get("failure")
    if failure:
        line += " at " if episode["outcome"] == "tree_failed" else "; last failure at "
        line += str(failure["path"])
        if failure.get("reason"):
            line += f" ({failure['reason']})"
    elif episode.get("error"):
        line += f" ({episode['error']})"
    return line


def _text(report: dict) -> str:
    from ..verify.fuzz import fault_from_json

    lines = [f"{report['tree']} on {report['task']} (seed {report['seed']}"
             + (f", limits x{report['limit_scale']:g}" if report["limit_scale"] != 1 else "") + ")"]
    space = report["space"]
    used = ", ".join(f"{name} x{use['invocations']} ({'/'.join(use['ways'])})"
                     for name, use in space["primitives"].items()) or "none"
    lines.append(f"primitives invoked: {used}")
    lines.append("world faults: " + (", ".join(fault_from_json(f).describe() for f in space["world_faults"])
                                     or "none"))
    failing_baseline = [name for name in report["scenarios"] if name not in report["passing_scenarios"]]
    if failing_baseline:
        lines.append("fails without any fault in: " + ", ".join(
            _episode_line({"scenario": name, **report["baseline"][name]}) for name in failing_baseline))
    if report["robustness"] is None:
        lines.append("robustness: n/a (the tree solves no scenario without faults)")
        return "\n".join(lines)
    lines.append(f"scenarios judged: {', '.join(report['passing_scenarios'])}")
    lines.append("robustness: " + _fraction(report["robustness"]))
    if report["er"] is not None:
        er = report["er"]
        lines.append("with the runtime validator: " + _fraction(er) + f", {er['repairs']} repair attempts")
        if er["rescued"]:
            lines.append("  rescued by repairs: " + ", ".join(er["rescued"]))
    if report["failing_plans"]:
        lines.append("failing single-fault plans (each minimal):")
        for outcome in report["failing_plans"]:
            lines.append(f"  {outcome['describe']:<44} {_episode_line(outcome['episodes'][-1])}")
    search = report["search"]
    if search and search["max_examples"]:
        found = search["found"]
        head = f"Hypothesis search ({search['max_examples']} examples, seed {search['seed']}"
        head += f", without the {search['excluded']} failing single faults)" if search["excluded"] else ")"
        if found is None:
            lines.append(f"{head}: no breaking plan found")
        else:
            lines.append(f"{head}: smallest breaking plan {found['describe']}")
            lines.append(f"  {_episode_line(found['episodes'][-1])}")
    lines.append(f"episodes run: {report['episodes']}")
    return "\n".join(lines)
