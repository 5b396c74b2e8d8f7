"""``btgen eval-text``: ROUGE, BLEU, node-type F1 and tree edit distance of predicted trees."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "eval-text",
        help="text and tree metrics of predicted trees against references",
        description="Compare predicted trees with reference trees: ROUGE-1/2/L/Lsum F1 (rouge-score), corpus BLEU "
                    "(sacrebleu), node-type F1 and Zhang-Shasha tree edit distance (zss). PREDICTIONS and "
                    "--references are JSONL files whose records carry the tree in \"output\" (or \"prediction\", "
                    "\"text\"), a JSON list of strings, or a folder of XML files; records are matched by \"id\" when "
                    "every prediction has one, else by order. Exit 0, or 2 when a file cannot be read.",
        epilog=examples("btgen eval-text predictions.jsonl --references datasets/btgen-synth/test.jsonl",
                        "btgen eval-text predictions.jsonl --references datasets/btgen-synth/test.jsonl --format json"),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("predictions", type=Path, metavar="PREDICTIONS")
    parser.add_argument("--references", required=True, type=Path, metavar="TEST.jsonl")
    parser.add_argument("--format", choices=("text", "json"), default="text")
    parser.set_defaults(func=run)


LABELS = (("rouge1", "ROUGE-1"), ("rouge2", "ROUGE-2"), ("rougeL", "ROUGE-L"), ("rougeLsum", "ROUGE-Lsum"),
          ("bleu", "BLEU"), ("node_type_f1", "node-type F1"), ("tree_edit_distance", "tree edit distance"),
          ("tree_edit_distance_normalized", "tree edit distance (normalized)"))


def run(args) -> int:
    from ..synth.textmetrics import evaluate, load_pairs

    predictions, references = load_pairs(args.predictions, args.references)
    scores = evaluate(predictions, references)
    if args.format == "json":
        print(json.dumps(scores, indent=2))
        return 0
    print(f"{scores['count']} pairs ({scores['unparsable']} predictions do not parse)")
    for key, label in LABELS:
        print(f"{label:34s} {scores[key]:8.2f}")
    return 0
