"""How much would choosing among sampled trees gain? Selection rules scored offline on suite runs.

Takes the ``results.json`` of a greedy run and of a sampled run of the conformance suite (the
candidates' trees and whether each passed are in them), and for every task pools the greedy
tree with the samples. Each selection rule then picks one tree per task from the prompt alone,
and the table shows how many tasks the picked trees pass, beside the oracle (a task counts when
any candidate passes: the most any rule could reach). Rules:

* ``greedy``       the greedy tree;
* ``named``        the most named values used (:func:`toolkit.generators.coverage.coverage`);
* ``named+order``  then the most of them in the order the description names them;
* ``ranking``      then the model's likelihood (``--likelihood``; what ``rerank`` does);
* ``likelihood``   the model's likelihood alone (``--likelihood``);
* ``most frequent`` the tree that occurs most often among the candidates.

The greedy tree wins ties everywhere. Usage::

    pytest conformance/ --generator btgenbot2 -n 2 --no-er --report runs/zs
    pytest conformance/ --generator btgenbot2 -n 2 --k 8 --temperature 0.7 --no-er --report runs/k8
    python benchmarks/bench_rerank.py runs/zs/results.json runs/k8/results.json [--likelihood] [--adapter DIR]
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
from dataclasses import replace
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from toolkit.generators.base import request_for_task  # noqa: E402
from toolkit.generators.coverage import named_values  # noqa: E402
from toolkit.generators.rerank import agreement, best_candidate  # noqa: E402
from toolkit.sim.task import load_task, tasks_dir  # noqa: E402


def attempts_by_task(path: str) -> dict[str, list[dict]]:
    found: dict[str, list[dict]] = collections.defaultdict(list)
    for attempt in json.loads(Path(path).read_text(encoding="utf-8"))["attempts"]:
        if attempt.get("tree"):
            found[attempt["task"]].append(attempt)
    return found


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("greedy", help="results.json of a greedy run (--k 1)")
    parser.add_argument("samples", help="results.json of a sampled run (--k N --temperature T)")
    parser.add_argument("--likelihood", action="store_true", help="score with the model too (loads it; minutes)")
    parser.add_argument("--adapter", help="adapter folder for --likelihood (default: the shipped one)")
    args = parser.parse_args(argv)

    greedy, samples = attempts_by_task(args.greedy), attempts_by_task(args.samples)
    decoder = loaded = None
    if args.likelihood:
        from toolkit.generators.btgenbot2 import model_prompt, shared_decoder

        loaded, decoder = shared_decoder(None, args.adapter, "fp32")
    rules = ["greedy", "named", "named+order"] + (["ranking", "likelihood"] if decoder else []) + ["most frequent"]
    passed = collections.Counter()
    tasks = sorted(set(greedy) & set(samples))
    for number, task_id in enumerate(tasks, 1):
        task = load_task(tasks_dir() / f"{task_id}.yaml")
        request = request_for_task(task)
        named = named_values(task.description, request.actions)
        pool = greedy[task_id][:1] + samples[task_id]
        likelihoods = [0.0] * len(pool)
        if decoder is not None:
            prompt = decoder.encode_chat(model_prompt(request, loaded.instruction))
            likelihoods = decoder.log_likelihood(
                prompt, [decoder.tokenizer(a["tree"], add_special_tokens=False)["input_ids"] for a in pool])
        found = [agreement(a["tree"], task.description, named, lk) for a, lk in zip(pool, likelihoods)]
        counts = collections.Counter(" ".join(a["tree"].split()) for a in pool)
        picks = {
            "greedy": 0,
            "named": best_candidate([replace(f, order=0, likelihood=0.0) for f in found]),
            "named+order": best_candidate([replace(f, likelihood=0.0) for f in found]),
            "ranking": best_candidate(found),
            "likelihood": best_candidate([replace(f, named=0, order=0) for f in found]),
            "most frequent": max(range(len(pool)), key=lambda i: (counts[" ".join(pool[i]["tree"].split())], -i)),
        }
        for rule in rules:
            passed[rule] += bool(pool[picks[rule]]["success"])
        passed["oracle"] += any(a["success"] for a in pool)
        print(f"  {number}/{len(tasks)} {task_id}: {len(pool)} candidates, "
              f"{sum(bool(a['success']) for a in pool)} pass", file=sys.stderr)
    width = max(len(rule) for rule in rules + ["oracle"])
    print(f"{len(tasks)} tasks, greedy tree plus up to {max(len(v) for v in samples.values())} samples each")
    for rule in rules + ["oracle"]:
        print(f"{rule:<{width}}  {passed[rule]:3d} tasks  {100 * passed[rule] / max(len(tasks), 1):6.2f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
