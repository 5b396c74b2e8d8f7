"""``btgen compare``: what changed between two conformance runs of the history."""

from __future__ import annotations

import argparse
import json

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "compare",
        help="compare two conformance runs (regressions first)",
        description="Read two runs from the SQLite results history and list the tasks that regressed (passed in "
                    "RUN_A, fail in RUN_B), those fixed, and the success counts. RUN may be a run id or `latest`. "
                    "`btgen compare --list` shows the runs. Exit 1 when there is a regression.",
        epilog=examples("btgen compare --list", "btgen compare 20261213-031500-ab12cd latest"),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("runs", nargs="*", metavar="RUN", help="RUN_A RUN_B")
    parser.add_argument("--history", metavar="PATH", help="history file (default ~/.cache/btgen/history.sqlite)")
    parser.add_argument("--list", action="store_true", help="list the runs in the history")
    parser.add_argument("--format", choices=("text", "json"), default="text")
    parser.set_defaults(func=run)


def run(args) -> int:
    import time

    from ..bench.history import History, compare
    from ..errors import BtgenError, error

    history = History(args.history)
    if args.list:
        for r in history.runs():
            when = time.strftime("%Y-%m-%d %H:%M", time.localtime(r["started"]))
            state = "finished" if r["finished"] else "unfinished"
            print(f"{r['run_id']}  {when}  {r['generator']}  {state}  {json.dumps(r['options'], sort_keys=True)}")
        return 0
    if len(args.runs) != 2:
        raise BtgenError(error("U001", "give two runs: btgen compare RUN_A RUN_B (or --list)"))
    resolved = []
    for run_name in args.runs:
        run_id = history.resolve(run_name, before=resolved[0] if resolved else None)
        if run_id is None:
            raise BtgenError(error("U001", f"no run {run_name!r} in {history.path}", hint="see btgen compare --list"))
        resolved.append(run_id)
    diff = compare(history, *resolved)
    if args.format == "json":
        print(json.dumps(diff, indent=2))
    else:
        print(f"{diff['run_a']} -> {diff['run_b']}: {diff['success_a']} -> {diff['success_b']} of {diff['tasks']} tasks")
        for key, label in (("regressions", "regressed"), ("fixes", "fixed"), ("only_in_a", "only in A"),
                           ("only_in_b", "only in B")):
            if diff[key]:
                print(f"  {label}: {', '.join(diff[key])}")
    return 1 if diff["regressions"] else 0
