"""``btgen synth``: build the synthetic instruction/tree dataset."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "synth",
        help="build the synthetic instruction/tree training dataset",
        description="Build Alpaca JSONL pairs (train.jsonl, test.jsonl) and a dataset card (README.md) in --out: "
                    "mined trees from the corpora (migrated, cleaned, validated) and trees sampled from a grammar "
                    "of patterns over the shipped and the inferred palettes, described by templates. Every tree "
                    "validates against its own action list and executes; every description mentions each "
                    "behaviour; the split is 95/5 by family; the build fails (D002) if a benchmark task leaks "
                    "in. The same --seed, --count and corpus give the same bytes. Exit 0 on success, 2 when "
                    "the corpus is missing or a check fails.",
        epilog=examples("btgen synth --out datasets/btgen-synth --seed 0 --corpus ../shared/corpus --count 5200",
                        "btgen synth --out /tmp/small --seed 1 --count 300",
                        "btgen synth --out /tmp/para --count 300 --paraphrase 'command:python rewrite.py'"),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--out", required=True, type=Path, metavar="DIR", help="output folder (created)")
    parser.add_argument("--seed", type=int, default=0, help="seed of every random choice (default 0)")
    parser.add_argument("--corpus", type=Path, default=Path("../shared/corpus"), metavar="PATH",
                        help="folder holding btgenbot-v1/ and tse-btcpp/ (default ../shared/corpus)")
    parser.add_argument("--count", type=int, default=5200, help="number of pairs (default 5200)")
    parser.add_argument("--paraphrase", metavar="GENERATOR", default=None,
                        help="rewrite a share of the template descriptions with this generator (e.g. openai:MODEL)")
    parser.add_argument("--paraphrase-share", type=float, default=0.2, metavar="P",
                        help="share of template descriptions sent to --paraphrase (default 0.2)")
    parser.add_argument("--max-seeds", type=int, default=None, metavar="N",
                        help="read only the first N records of each corpus (quick trial builds)")
    parser.add_argument("--motifs", type=int, default=0, metavar="N",
                        help="add N task-shaped trees with plain-spoken descriptions (battery checks, doors, "
                             "searches, detours, full bins; toolkit/synth/motifs.py), split on their own (default 0)")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    parser.set_defaults(func=run)


def run(args) -> int:
    from ..errors import BtgenError, error
    from ..synth.pipeline import Config, build, write

    if args.motifs < 0:
        raise BtgenError(error("U001", "--motifs must be 0 or more"))
    if args.count < 1:
        raise BtgenError(error("U001", "--count must be at least 1"))
    started = time.perf_counter()

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"synth: {message} ({time.perf_counter() - started:.1f} s)", file=sys.stderr, flush=True)

    config = Config(seed=args.seed, count=args.count, corpus=args.corpus, paraphrase=args.paraphrase,
                    paraphrase_share=args.paraphrase_share, max_seeds=args.max_seeds,
                    motifs=args.motifs)
    result = build(config, progress)
    command = f"btgen synth --out {args.out} --seed {args.seed} --corpus {args.corpus} --count {args.count}"
    if args.max_seeds is not None:
        command += f" --max-seeds {args.max_seeds}"
    if args.motifs:
        command += f" --motifs {args.motifs}"
    if args.paraphrase:
        command += f" --paraphrase '{args.paraphrase}' --paraphrase-share {args.paraphrase_share}"
    try:
        paths = write(result, args.out, command)
    except OSError as exc:
        raise BtgenError(error("U001", f"cannot write to {args.out}: {exc.strerror or exc}",
                               hint="--out must be a folder that can be created or written"))
    progress(f"wrote {len(result.train)} train and {len(result.test)} test records to {args.out} "
             f"(0 leakage findings)")
    print(f"{paths['train']}\n{paths['test']}\n{paths['card']}")
    return 0
