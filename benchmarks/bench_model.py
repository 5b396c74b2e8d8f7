"""Decoding speed of the embedded model: constrained against unconstrained, and the speed levers.

For each of the first ``--tasks`` benchmark tasks (zero-shot prompts), in the same run and
interleaved task by task so that load on the machine hits every configuration alike:

* ``free``          unconstrained greedy decoding (the baseline of every ratio), fp32;
* ``grammar``       grammar-constrained, one token per forward pass, fp32;
* ``grammar+jf``    constrained with jump-forward (forced tokens fed with the next pass), fp32;
* ``grammar+jf bf16`` the same with bf16 weights;
* ``k=3 batch``     three constrained samples in one batched call (each row jumping forward as far
                    as its grammar allows), against the same batch without jump-forward
                    (``k=3 batch no-jf``) and against three calls in a row;
* ``no KV cache``   a short greedy run recomputing the whole sequence at every step.

Printed per configuration: completion tokens per second of decoding (prefill excluded), latency
per tree (median and p90, prefill included), the share of answers the validator accepts, and
the ratios against ``free``. The grammar's own cost (mask computation) is printed separately.
Usage::

    python benchmarks/bench_model.py [--tasks 6] [--max-new-tokens 256] [--json out.json]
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

from toolkit.generators import request_for_task  # noqa: E402
from toolkit.palette import find_palette  # noqa: E402
from toolkit.sim.task import load_task, tasks_dir  # noqa: E402
from toolkit.sim.world import load_world  # noqa: E402
from toolkit.verify.validator import ValidationOptions, validate_text  # noqa: E402


def p90(values):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(0.9 * (len(ordered) - 1))))]


def no_cache_rate(decoder, prompt_ids, steps: int) -> float:
    import torch

    ids = list(prompt_ids)
    with torch.inference_mode():
        t0 = time.perf_counter()
        for _ in range(steps):
            logits = decoder.model(input_ids=torch.tensor([ids]), use_cache=False, logits_to_keep=1).logits
            ids.append(int(torch.argmax(logits[0, -1])))
        return steps / (time.perf_counter() - t0)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", type=int, default=6)
    parser.add_argument("--max-new-tokens", type=int, default=256)
    parser.add_argument("--adapter", help="adapter folder (default: the shipped one; 'none' for the base model)")
    parser.add_argument("--json", metavar="OUT.json")
    args = parser.parse_args(argv)

    from toolkit.generators.btgenbot2 import model_prompt, shared_decoder

    t0 = time.perf_counter()
    loaded32, dec32 = shared_decoder(None, args.adapter, "fp32")
    loaded16, dec16 = shared_decoder(None, args.adapter, "bf16")
    print(f"models loaded in {time.perf_counter() - t0:.1f} s: {loaded32.describe()}; {loaded16.describe()}",
          file=sys.stderr)
    files = sorted(tasks_dir().glob("*.yaml"))
    # spread over domains and levels: every len/tasks-th task
    step = max(1, len(files) // max(1, args.tasks))
    chosen = [load_task(p) for p in files[::step][: args.tasks]]
    configs = ["free", "grammar", "grammar+jf", "grammar+jf bf16", "k=3 batch", "k=3 batch no-jf", "k=3 sequential"]
    rows = {c: {"tokens": 0, "decode_s": 0.0, "latency": [], "valid": 0, "trees": 0, "grammar_s": 0.0,
                "steps": 0} for c in configs}
    compile_s = []
    for task in chosen:
        request = request_for_task(task)
        palette = find_palette(task.palette).bind(load_world(task.world).bindings())
        options = ValidationOptions(actions=frozenset(request.action_names))
        ids = dec32.encode_chat(model_prompt(request, loaded32.instruction))
        t = time.perf_counter()
        g32 = dec32.compiled(request.actions)
        compile_s.append(time.perf_counter() - t)
        g16 = dec16.compiled(request.actions)
        runs = {
            "free": lambda: dec32.sample(ids, grammar=None, max_new_tokens=args.max_new_tokens),
            "grammar": lambda: dec32.sample(ids, grammar=g32, actions=request.actions,
                                            max_new_tokens=args.max_new_tokens, jump_forward=False),
            "grammar+jf": lambda: dec32.sample(ids, grammar=g32, actions=request.actions,
                                               max_new_tokens=args.max_new_tokens),
            "grammar+jf bf16": lambda: dec16.sample(ids, grammar=g16, actions=request.actions,
                                                    max_new_tokens=args.max_new_tokens),
            "k=3 batch": lambda: [dec32.sample(ids, k=3, grammar=g32, actions=request.actions, temperature=0.7,
                                               max_new_tokens=args.max_new_tokens, seed=1)],
            "k=3 batch no-jf": lambda: [dec32.sample(ids, k=3, grammar=g32, actions=request.actions,
                                                     temperature=0.7, max_new_tokens=args.max_new_tokens, seed=1,
                                                     jump_forward=False)],
            "k=3 sequential": lambda: [dec32.sample(ids, grammar=g32, actions=request.actions, temperature=0.7,
                                                    max_new_tokens=args.max_new_tokens, seed=s) for s in (1, 2, 3)],
        }
        for name in configs:
            out = runs[name]()
            stats_list = out if isinstance(out, list) else [out]
            row = rows[name]
            wall = sum(s.seconds for s in stats_list)
            row["latency"].append(wall / sum(len(s.samples) for s in stats_list))
            for stats in stats_list:
                row["decode_s"] += stats.seconds - stats.prefill_seconds
                row["grammar_s"] += stats.grammar_seconds
                for sample in stats.samples:
                    row["tokens"] += sample.tokens
                    row["steps"] += sample.steps
                    row["trees"] += 1
                    row["valid"] += validate_text(sample.text, palette, options=options).valid
        print(f"  {task.id}: " + ", ".join(f"{c} {rows[c]['latency'][-1]:.2f} s" for c in configs), file=sys.stderr)
    base = rows["free"]
    base_rate = base["tokens"] / base["decode_s"]
    base_latency = statistics.median(base["latency"])
    print(f"\n{len(chosen)} tasks, max_new_tokens {args.max_new_tokens}, grammar compile median "
          f"{statistics.median(compile_s):.2f} s per action list (cached afterwards)")
    print(f"{'configuration':<18} {'tok/s':>7} {'x free':>7} {'steps/tree':>10} {'median s':>9} {'p90 s':>7} "
          f"{'x free':>7} {'valid':>7} {'mask ms/step':>12}")
    table = {}
    for name in configs:
        row = rows[name]
        rate = row["tokens"] / row["decode_s"] if row["decode_s"] else 0.0
        median = statistics.median(row["latency"])
        mask = 1000 * row["grammar_s"] / max(row["steps"], 1)
        table[name] = {"tokens_per_s": rate, "median_s": median, "p90_s": p90(row["latency"]),
                       "valid": row["valid"] / row["trees"], "steps_per_tree": row["steps"] / row["trees"],
                       "tokens_per_tree": row["tokens"] / row["trees"], "mask_ms_per_step": mask}
        print(f"{name:<18} {rate:7.1f} {rate / base_rate:7.2f} {row['steps'] / row['trees']:10.1f} {median:9.2f} "
              f"{p90(row['latency']):7.2f} {median / base_latency:7.2f} {100 * row['valid'] / row['trees']:6.0f}% "
              f"{mask:12.2f}")
    request = request_for_task(chosen[0])
    ids = dec32.encode_chat(model_prompt(request, loaded32.instruction))
    cached = dec32.sample(ids, grammar=None, max_new_tokens=24)
    with_cache = 24 / (cached.seconds - cached.prefill_seconds)
    without = no_cache_rate(dec32, ids, 12)
    print(f"KV cache: {with_cache:.1f} tok/s with, {without:.2f} tok/s without ({with_cache / without:.1f}x), "
          f"{len(ids)}-token prompt")
    if args.json:
        Path(args.json).write_text(json.dumps({"tasks": [t.id for t in chosen], "table": table,
                                               "kv_cache": {"with": with_cache, "without": without},
                                               "compile_s": compile_s}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
