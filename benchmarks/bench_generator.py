"""Latency per tree of the whole ``btgenbot2`` generator on the benchmark tasks, option against option.

``bench_model.py`` times the decoder alone on a few prompts; this one times what the suite asks:
``generate`` on each task's request (grounding, guards, drafts, trimming and cover placement
included), one tree at a time, the way a robot asks for one tree. Each variant is a set of
generator options; the variants run interleaved task by task in one process (the order flips
every task), so load on the machine hits them alike, and every ratio is against the first variant
in the same run. Options that only change speed (``speculate``) must give the same trees: the
benchmark counts the trees that differ from the first variant's and exits 1 when a variant marked
``same`` differs.

Usage::

    python benchmarks/bench_generator.py                              # speculate 8 (default), 4, 0
    python benchmarks/bench_generator.py --shots 1 --tasks 'manip-*'
    python benchmarks/bench_generator.py --variant default: --variant greedy-only:speculate=0 \\
        --variant no-ground:ground=false --different no-ground --json out.json

A variant is ``NAME:KEY=VALUE,KEY=VALUE`` (``NAME:`` alone for the defaults). Threads: torch's
default (all cores) unless ``--threads`` says otherwise.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_model import p90  # noqa: E402  (the benchmark beside this one)
from toolkit.generators import request_for_task  # noqa: E402
from toolkit.generators.btgenbot2 import BtgenBot2Generator  # noqa: E402
from toolkit.sim.task import load_task, tasks_dir  # noqa: E402

DEFAULT_VARIANTS = ("speculate=8:speculate=8", "speculate=4:speculate=4", "speculate=0:speculate=0")


def parse_variant(text: str) -> tuple[str, dict]:
    """``NAME:KEY=VALUE,...`` as a name and generator options (values stay strings, as on the CLI)."""
    name, sep, rest = text.partition(":")
    if not sep or not name:
        raise SystemExit(f"bench_generator: variant {text!r} is not NAME:KEY=VALUE,... (NAME: for the defaults)")
    options = {}
    for item in filter(None, rest.split(",")):
        key, eq, value = item.partition("=")
        if not eq:
            raise SystemExit(f"bench_generator: option {item!r} of variant {name!r} is not KEY=VALUE")
        options[key.strip()] = value.strip()
    return name, options


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--variant", action="append", metavar="NAME:KEY=VALUE,...",
                        help="generator options to time (repeatable; default: speculate 8, 4 and 0)")
    parser.add_argument("--different", action="append", default=[], metavar="NAME",
                        help="a variant expected to write other trees (not counted as a failure)")
    parser.add_argument("--tasks", default="*", help="task id pattern (default: all 52)")
    parser.add_argument("--shots", type=int, default=0, help="worked examples per request (default 0)")
    parser.add_argument("--threads", type=int, help="torch threads (default: torch's own)")
    parser.add_argument("--json", metavar="OUT.json")
    args = parser.parse_args(argv)

    import torch

    if args.threads:
        torch.set_num_threads(args.threads)
    variants = [parse_variant(v) for v in (args.variant or DEFAULT_VARIANTS)]
    names = [name for name, _ in variants]
    if len(set(names)) != len(names):
        raise SystemExit("bench_generator: variant names must differ")
    tasks = [load_task(p) for p in sorted(tasks_dir().glob("*.yaml"))]
    tasks = [t for t in tasks if fnmatch.fnmatch(t.id, args.tasks)]
    if not tasks:
        raise SystemExit(f"bench_generator: --tasks {args.tasks!r} matches no task")
    unknown = sorted(set(args.different) - set(names))
    if unknown:
        raise SystemExit(f"bench_generator: --different {', '.join(unknown)} names no variant ({', '.join(names)})")
    try:
        generators = {name: BtgenBot2Generator(**options) for name, options in variants}
    except (TypeError, ValueError) as problem:   # an unknown option or a value it does not take
        raise SystemExit(f"bench_generator: {problem}") from None
    warm = request_for_task(tasks[0], shots=args.shots)
    for generator in generators.values():  # model load, drafts table and grammar caches off the clock
        generator.generate(warm)

    seconds = {name: [] for name in names}
    trees = {name: [] for name in names}
    tokens = {name: 0 for name in names}
    print(f"{len(tasks)} tasks, shots {args.shots}, {torch.get_num_threads()} torch threads, "
          f"variants: {', '.join(names)}", flush=True)
    for index, task in enumerate(tasks):
        request = request_for_task(task, shots=args.shots)
        for name in (names if index % 2 == 0 else names[::-1]):
            start = time.perf_counter()
            result = generators[name].generate(request)
            seconds[name].append(time.perf_counter() - start)
            candidate = result.candidates[0] if result.candidates else None
            trees[name].append(candidate.xml if candidate else None)
            tokens[name] += (candidate.completion_tokens or 0) if candidate else 0
        print(f"[{index + 1}/{len(tasks)}] {task.id:16} "
              + " ".join(f"{name} {seconds[name][-1]:.2f}s" for name in names), flush=True)

    base = names[0]
    base_median = statistics.median(seconds[base])
    print(f"\n{'variant':20} {'median s':>9} {'p90 s':>7} {'total s':>8} {'tok/s':>6} {'x ' + base:>12} {'trees differ':>13}")
    table, failed = {}, []
    for name in names:
        median = statistics.median(seconds[name])
        total = sum(seconds[name])
        differ = sum(a != b for a, b in zip(trees[base], trees[name]))
        table[name] = {"options": dict(variants[names.index(name)][1]), "median_s": median,
                       "p90_s": p90(seconds[name]), "total_s": total,
                       "tokens_per_s": tokens[name] / total if total else None,
                       "median_vs_first": median / base_median if base_median else None, "trees_differ": differ}
        print(f"{name:20} {median:9.2f} {table[name]['p90_s']:7.2f} {total:8.1f} "
              f"{table[name]['tokens_per_s'] or 0:6.1f} {table[name]['median_vs_first']:12.2f} {differ:13d}")
        if differ and name not in args.different:
            failed.append(name)
    if args.json:
        Path(args.json).write_text(json.dumps({"tasks": [t.id for t in tasks], "shots": args.shots,
                                               "threads": torch.get_num_threads(), "variants": table}, indent=2))
    if failed:
        print(f"bench_generator: {', '.join(failed)} wrote other trees than {base} "
              "(pass --different NAME where that is expected)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
