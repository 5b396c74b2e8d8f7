"""``btgen mix``: add one-shot and repair (retry and fallback) records to a training split."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "mix",
        help="add one-shot and repair records to a training split (for --shots 1 and --er)",
        description="Write a training file: the records of TRAIN, then --one-shot records whose prompt carries "
                    "the nearest other training record as a worked example (as `--shots 1` prompts), then "
                    "--repairs records that ask for the replacement of a failing action leaf (as error "
                    "recovery prompts; the answer retries the leaf), then --recoveries repair records made by "
                    "taking a Fallback around an action leaf out of a training tree and failing the bare leaf "
                    "(the answer is the Fallback the tree had), then --preconditions repair records whose failing step lacks "
                    "the step before it (the answer is the pair). Train on it with `btgen train OUT`. The "
                    "same TRAIN, counts and --seed give the same bytes. Exit 0 on success, 2 on a usage or "
                    "input error.",
        epilog=examples("btgen mix datasets/btgen-synth/train.jsonl --out ~/.cache/btgen/mix.jsonl "
                        "--one-shot 800 --repairs 800 --recoveries 800",
                        "btgen train ~/.cache/btgen/mix.jsonl --out runs/mix --init-adapter "
                        "toolkit/model/adapters/btgenbot2"),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("train", type=Path, metavar="TRAIN", help="a training split (btgen synth's train.jsonl)")
    parser.add_argument("--out", required=True, type=Path, metavar="FILE", help="the JSONL file to write")
    parser.add_argument("--one-shot", type=int, default=800, metavar="N",
                        help="one-shot records to add (default 800)")
    parser.add_argument("--repairs", type=int, default=800, metavar="N",
                        help="retry repair records to add (default 800)")
    parser.add_argument("--recoveries", type=int, default=800, metavar="N",
                        help="fallback repair records to add, as many as the split's trees allow (default 800)")
    parser.add_argument("--preconditions", type=int, default=0, metavar="N",
                        help="precondition repair records to add: a set-up step (Pick before Place, GoToDock "
                             "before Charge, MoveTo before OpenDoor) taken out of a training tree, the next step "
                             "failing for want of it, the pair as the answer (default 0)")
    parser.add_argument("--derived-only", action="store_true",
                        help="write only the added records, not TRAIN's own (the data of a repair adapter)")
    parser.add_argument("--focus", metavar="SOURCE", default=None,
                        help="keep only TRAIN's records of this source (e.g. motif) plus --replay others: "
                             "the data of a later training stage")
    parser.add_argument("--replay", type=int, default=0, metavar="N",
                        help="with --focus, N records of the other sources kept beside them (default 0)")
    parser.add_argument("--seed", type=int, default=0, help="seed of every random choice (default 0)")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    parser.set_defaults(func=run)


def run(args) -> int:
    from ..errors import BtgenError, error
    from ..synth.mix import build_mix, write_mix

    started = time.perf_counter()

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"mix: {message} ({time.perf_counter() - started:.1f} s)", file=sys.stderr, flush=True)

    records = build_mix(args.train, repairs=args.repairs, one_shot=args.one_shot, recoveries=args.recoveries,
                        preconditions=args.preconditions, derived_only=args.derived_only,
                        focus=args.focus, replay=args.replay,
                        seed=args.seed, progress=progress)
    try:
        path = write_mix(records, args.out)
    except OSError as exc:
        raise BtgenError(error("U001", f"cannot write {args.out}: {exc.strerror or exc}"))
    progress(f"wrote {len(records)} records to {path}")
    print(path)
    return 0
