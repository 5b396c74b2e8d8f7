"""ROUGE/BLEU of the model's trees on the held-out split, constrained and free, in the same run.

For each of the first ``--limit`` records of the test split, the model (``--adapter``, default
the shipped one) answers the record's prompt once with grammar-constrained greedy decoding
(the grammar compiled from the record's own action list, as ``btgen serve`` does for a prompt,
its places and objects narrowed to those the description names unless ``--no-ground``)
and, unless ``--no-free``, once unconstrained; with ``--speculate N`` twice more, constrained
with drafts of up to N tokens per forward pass: ``spec-ngram`` guesses from the n-gram table of
the training split's trees (:mod:`toolkit.model.drafts`), ``spec-lookup`` by prompt lookup alone
(greedy decoding's own answer in fewer passes: the run counts the answers that differ from the
constrained ones). The answers are scored against the record's tree
with :func:`toolkit.synth.textmetrics.evaluate` (ROUGE-1/2/L/Lsum, corpus BLEU, node-type F1,
tree edit distance); latency per tree and tokens per second are printed beside them. The
BTGenBot-2 paper reports ROUGE 82.2 and BLEU 74.8 on its own held-out split.

Usage::

    python benchmarks/bench_text.py [--limit 60] [--adapter DIR] [--speculate 8] [--no-free]
                                    [--predictions out.jsonl] [--json out.json]

Predictions are written as JSONL (``id``, ``output``, ``mode``) so that ``btgen eval-text`` can
score them again.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from bench_model import p90  # noqa: E402  (the benchmark beside this one)
from toolkit.generators.btgenbot2 import model_prompt, prompt_head, shared_decoder  # noqa: E402
from toolkit.generators.corpus import shot_corpus  # noqa: E402
from toolkit.generators.coverage import grounded_actions  # noqa: E402
from toolkit.model.drafts import drafts_for_corpus  # noqa: E402
from toolkit.model.server import request_from_prompt  # noqa: E402
from toolkit.synth.textmetrics import evaluate  # noqa: E402
from toolkit.train.data import prompt_text, read_jsonl  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--test", default=str(REPO / "datasets" / "btgen-synth" / "test.jsonl"))
    parser.add_argument("--limit", type=int, default=60, help="records scored (default 60; the split has 260)")
    parser.add_argument("--adapter", help="adapter folder (default: the shipped one; 'none' for the base model)")
    parser.add_argument("--max-new-tokens", type=int, default=512)
    parser.add_argument("--no-free", action="store_true", help="skip the unconstrained answers")
    parser.add_argument("--no-ground", action="store_true",
                        help="constrained modes offer every value of the world (btgenbot2's ground=false)")
    parser.add_argument("--speculate", type=int, default=0, metavar="N",
                        help="also decode constrained with drafts of up to N tokens (modes spec-ngram, spec-lookup)")
    parser.add_argument("--predictions", metavar="OUT.jsonl")
    parser.add_argument("--json", metavar="OUT.json")
    args = parser.parse_args(argv)

    records = read_jsonl(args.test, limit=args.limit)
    loaded, decoder = shared_decoder(None, args.adapter, "fp32")
    print(f"model: {loaded.describe()}; {len(records)} test records", file=sys.stderr)
    modes = ["constrained"] + ([] if args.no_free else ["free"]) + (["spec-ngram", "spec-lookup"] if args.speculate else [])
    ngram = drafts_for_corpus(shot_corpus(), decoder.tokenizer) if args.speculate else None
    rows = {m: {"texts": [], "latency": [], "tokens": 0, "decode_s": 0.0, "steps": 0, "drafted": 0, "accepted": 0}
            for m in modes}
    lines = []
    for number, record in enumerate(records, 1):
        request = request_from_prompt(prompt_text(record))
        decoder.share_head(prompt_head(decoder, loaded.instruction, request))   # as btgenbot2 does, every mode
        ids = decoder.encode_chat(model_prompt(request, loaded.instruction))
        grounded = request.actions if args.no_ground else grounded_actions(request.description, request.actions)
        for mode in modes:
            actions = grounded if mode != "free" else request.actions
            grammar = decoder.compiled(actions) if mode != "free" and actions else None
            decoder.drafts = ngram if mode == "spec-ngram" else None
            t0 = time.perf_counter()
            stats = decoder.sample(ids, grammar=grammar, actions=actions, max_new_tokens=args.max_new_tokens,
                                   speculate=args.speculate if mode.startswith("spec") else 0)
            took = time.perf_counter() - t0
            sample = stats.samples[0]
            row = rows[mode]
            row["texts"].append(sample.text)
            row["latency"].append(took)
            row["tokens"] += sample.tokens
            row["decode_s"] += stats.seconds - stats.prefill_seconds
            row["steps"] += sample.steps
            row["drafted"] += sample.drafted
            row["accepted"] += sample.accepted
            lines.append({"id": record.get("id"), "mode": mode, "output": sample.text})
        if number % 10 == 0 or number == len(records):
            print(f"  {number}/{len(records)} records", file=sys.stderr)
    references = [r["output"] for r in records]
    table = {}
    print(f"\n{len(records)} records of {args.test}; paper: ROUGE 82.2, BLEU 74.8")
    print(f"{'mode':<12} {'ROUGE-1':>8} {'ROUGE-2':>8} {'ROUGE-L':>8} {'BLEU':>6} {'node F1':>8} {'TED':>6} "
          f"{'median s':>9} {'p90 s':>6} {'tok/s':>6} {'passes':>7} {'x constr':>8}")
    for mode in modes:
        row = rows[mode]
        metrics = evaluate(row["texts"], references)
        rate = row["tokens"] / row["decode_s"] if row["decode_s"] else 0.0
        median = statistics.median(row["latency"])
        base = statistics.median(rows["constrained"]["latency"])
        table[mode] = {"metrics": metrics, "median_s": median, "p90_s": p90(row["latency"]), "tokens_per_s": rate,
                       "forward_passes": row["steps"], "median_vs_constrained": median / base if base else None}
        print(f"{mode:<12} {metrics['rouge1']:8.1f} {metrics['rouge2']:8.1f} {metrics['rougeL']:8.1f} "
              f"{metrics['bleu']:6.1f} {metrics['node_type_f1']:8.1f} {metrics['tree_edit_distance']:6.1f} "
              f"{median:9.2f} {table[mode]['p90_s']:6.2f} {rate:6.1f} {row['steps']:7d} {median / base:8.2f}")
    for mode in modes:
        if not mode.startswith("spec"):
            continue
        row = rows[mode]
        differ = sum(a != b for a, b in zip(row["texts"], rows["constrained"]["texts"]))
        table[mode].update(drafted=row["drafted"], accepted=row["accepted"], differing_answers=differ)
        print(f"{mode}: {row['accepted']} of {row['drafted']} draft tokens kept "
              f"({100 * row['accepted'] / max(1, row['drafted']):.0f}%), {differ} of {len(records)} answers "
              f"differ from the constrained ones")
    if args.predictions:
        Path(args.predictions).write_text("".join(json.dumps(line) + "\n" for line in lines), encoding="utf-8")
    if args.json:
        Path(args.json).write_text(json.dumps({"records": len(records), "model": loaded.describe(),
                                               "table": table}, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
