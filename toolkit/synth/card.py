"""The dataset card: what the files hold, how they were made, and their statistics.

Everything in the card is computed from the records and the build's counters,
so the card, like the data, is the same for the same seed (no timings, no
absolute paths). Token counts are a simple regular-expression count (words
and single punctuation marks), not a model tokenizer's.
"""

from __future__ import annotations

import re
import statistics
from collections import Counter
from typing import Iterable

from ..tree.parse import parse_document

_TOKEN = re.compile(r"\w+|[^\w\s]")
NODE_BINS = ((1, 3), (4, 6), (7, 10), (11, 15), (16, 20), (21, 30), (31, 40))


def token_count(text: str) -> int:
    return len(_TOKEN.findall(text))


def _summary(values: list[int]) -> str:
    if not values:
        return "-"
    ordered = sorted(values)
    p95 = ordered[min(len(ordered) - 1, int(round(0.95 * (len(ordered) - 1))))]
    return (f"min {ordered[0]}, median {statistics.median(ordered):g}, mean {statistics.fmean(ordered):.1f}, "
            f"p95 {p95}, max {ordered[-1]}")


def node_types(records: Iterable[dict]) -> Counter:
    counts: Counter = Counter()
    for record in records:
        for node, _ in parse_document(record["output"]).walk():
            counts["SubTree" if node.is_subtree else node.type_id] += 1
    return counts


def statistics_of(records: list[dict]) -> dict:
    """The numbers the card prints (also used by the tests)."""
    return {
        "count": len(records),
        "sources": Counter(r["source"] for r in records),
        "palettes": Counter(r["palette"] if r["world"] is None else f"{r['palette']} ({r['world']})"
                            for r in records),
        "nodes": [r["nodes"] for r in records],
        "depth": Counter(r["depth"] for r in records),
        "families": len({r["family"] for r in records}),
        "distractors": sum(1 for r in records if r["distractors"]),
        "paraphrased": sum(1 for r in records if r["paraphrased"]),
        "input_tokens": [token_count(r["input"]) for r in records],
        "output_tokens": [token_count(r["output"]) for r in records],
        "prompt_tokens": [token_count(r["instruction"]) + token_count(r["input"]) for r in records],
    }


def _table(rows: list[tuple], header: tuple) -> str:
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def card(result, command: str) -> str:
    records = result.records
    stats = statistics_of(records)
    train, test = statistics_of(result.train), statistics_of(result.test)
    total = stats["count"] or 1
    histogram = []
    for low, high in NODE_BINS:
        n = sum(1 for v in stats["nodes"] if low <= v <= high)
        histogram.append((f"{low}-{high}", n, f"{100 * n / total:.1f}%"))
    depth_rows = [(d, n, f"{100 * n / total:.1f}%") for d, n in sorted(stats["depth"].items())]
    types = node_types(records)
    type_rows = [(t, n) for t, n in sorted(types.items(), key=lambda item: (-item[1], item[0]))[:40]]
    corpus = result.corpus
    rejected = ", ".join(f"{why} {n}" for why, n in result.rejected.items()) or "none"
    parts = [
        "# btgen-synth: instruction/tree pairs for BehaviorTree.CPP v4",
        "",
        "Alpaca-style records (`instruction`, `input`, `output`) for fine-tuning a small model to write "
        "BehaviorTree.CPP v4 trees from an operator's description and the robot's action list, built by "
        "`btgen synth` (`toolkit/synth/`) without any paid API.",
        "",
        "Rebuilt byte for byte with:",
        "",
        "```sh",
        command,
        "```",
        "",
        "## Files",
        "",
        f"* `train.jsonl`: {train['count']} records in {train['families']} families",
        f"* `test.jsonl`: {test['count']} records in {test['families']} families (no family on both sides)",
        "",
        "Each line is one JSON object with the keys `instruction` (btgen's instruction text, "
        "`toolkit.generators.prompt.INSTRUCTION`), `input` (the description, a blank line, "
        "`Actions: [Name (parameters: a, b), ...]` and, for world-bound ports, a `Values:` line, written by "
        "`toolkit.generators.prompt.alpaca_input`, the same function that renders inference prompts), "
        "`output` (the v4 XML tree), and metadata: `id`, `source`, `family`, `palette` (`mobile_base`, "
        "`tabletop_manipulator`, or `inferred` for a palette inferred from the tree), `world`, `nodes`, "
        "`depth` (SubTrees expanded), `distractors` (how many listed actions the tree does not use) and "
        "`paraphrased`.",
        "",
        "```python",
        "from datasets import load_dataset",
        "data = load_dataset(\"json\", data_files={\"train\": \"train.jsonl\", \"test\": \"test.jsonl\"})",
        "```",
        "",
        "## Sources",
        "",
        _table([(s, n, f"{100 * n / total:.1f}%") for s, n in sorted(stats["sources"].items())],
               ("source", "records", "share")),
        "",
        "* `grammar`: trees sampled from a grammar of patterns (waypoint sequences, fallbacks between "
        "alternatives, retries, RecoveryNode with recovery actions, condition-guarded actions, reactive "
        "checks, parallel monitors, loops over queues, timeouts, SubTrees with port remapping) over the "
        "shipped palettes, with the values of the warehouse, office and tabletop worlds, described by "
        "jinja2 templates.",
        f"* `btgenbot-v1`: {corpus.get('btgenbot_kept', 0)} of the {corpus.get('btgenbot_read', 0)} "
        "BTGenBot-v1 records pass: their v3 tree migrates to v4, validates against the palette inferred "
        "from it, and their GPT-3.5 summary names at least 60% of the tree's custom nodes and does not "
        "hedge; the summary is kept as the description, the tree is cleaned (compact nodes, no comments, no "
        "TreeNodesModel). Records that fail the later checks are dropped.",
        f"* `tse`: mined trees ({corpus.get('tse_valid', 0)} of the {corpus.get('tse_read', 0)} TSE files "
        "migrate and validate, plus the BTGenBot-v1 trees) of at most 16 nodes, described by the templates.",
        f"* `grammar-inferred`: trees sampled by the grammar over the node vocabulary of "
        f"{corpus.get('vocabularies', 0)} mined palettes, with attribute sets the mined trees used.",
        *([] if not stats["sources"].get("motif") else [
            "* `motif` (`--motifs N`): task-shaped trees (a battery check before or during a trip, a door on the "
            "way that may be shut or stuck, a skipped stop behind a shut door, a branch on whether an object "
            "is there, a search over places (looking more than once where the camera may miss), a detour, a "
            "fallback drop-off, a battery watched during a trip, a path replanned while driving, a recovery "
            "before a retry, a patrol that returns, a full bin, a bin filled until full, a job already done, a "
            "grasp that may slip, a covered cube, a drop from above, a tower, a cube found by colour, cubes "
            "sorted by colour or size) over the shipped worlds, each described in "
            "one of several plain-spoken phrasings that say why a step may fail (`toolkit/synth/motifs.py`); "
            "up to 40 records per tree skeleton, split on their own so the other records' split is unchanged. "
            "Their descriptions leave implied steps implied (\"put the cube in the bin\" is a Pick and a "
            "Place), so the per-behaviour mention check does not apply to them."]),
        "",
        "The corpora themselves are read from `--corpus` and never copied; only what is derived is here.",
        "",
        "## Statistics",
        "",
        f"{stats['count']} records, {stats['families']} families; {stats['distractors']} prompts "
        f"({100 * stats['distractors'] / total:.1f}%) list distractor actions; {stats['paraphrased']} "
        "descriptions paraphrased.",
        "",
        _table([(p, n, f"{100 * n / total:.1f}%") for p, n in sorted(stats["palettes"].items())],
               ("palette (world)", "records", "share")),
        "",
        f"Nodes per record (all BehaviorTrees): {_summary(stats['nodes'])}.",
        "",
        _table(histogram, ("nodes", "records", "share")),
        "",
        "Depth (main tree, SubTrees expanded):",
        "",
        _table(depth_rows, ("depth", "records", "share")),
        "",
        "Token lengths (regular-expression tokens: words and punctuation marks):",
        "",
        _table([("input", _summary(stats["input_tokens"])), ("output", _summary(stats["output_tokens"])),
                ("instruction + input", _summary(stats["prompt_tokens"]))], ("field", "tokens")),
        "",
        "Node types (occurrences over all records, the 40 most frequent):",
        "",
        _table(type_rows, ("node", "count")),
        "",
        "## Checks every record passed",
        "",
        "* **Valid**: the validator (`toolkit.verify.validator`, graph checks on) accepts the tree against "
        "the record's own action list: `btgen validate` with `--palette` (the shipped palette bound to the "
        "record's world, or the palette inferred from the tree) and `--actions` (the names in `input`) "
        "gives no error. `tests/test_synth_dataset.py` re-validates every committed record.",
        "* **Executable**: the executor builds the tree and ticks it to the end with leaves that succeed; "
        "for the shipped palettes every leaf also has a simulator skill.",
        "* **Described**: template descriptions pass the mention check (`toolkit/synth/mentions.py`): every "
        "control or decorator that changes the behaviour has its cue words, every count, duration and rate "
        "is stated, every world value, enum and literal is named, every leaf has its words.",
        "* **No leakage**: no description shares an 8-word run with a benchmark task's description and no "
        "tree is a benchmark reference tree (canonical form); samples that would are dropped while sampling, "
        f"and the check on the written records found {len(result.findings)} findings.",
        f"* Candidates dropped while sampling: {rejected}.",
        "",
        "## How this avoids the hygiene problems of BTGenBot-2's released data",
        "",
        "* *Nodes BehaviorTree.CPP does not have*: every node is a BT.CPP 4.10 built-in or a node of the "
        "record's palette, which the validator checks exactly as BT.CPP's factory would (`V101`); v3 names "
        "are migrated or the tree is dropped.",
        "* *Decorators with two children*: child counts are checked (`V105`) for every built-in, palette "
        "and inferred node, and the executor must build the tree.",
        "* *Leaves missing from the action list*: the action list is computed from the tree (every custom "
        "node it uses) and validated with `--actions` (`V116`); distractors are only ever added.",
        "* *A random split that leaks variants of one tree*: the split is by family (a mined tree, its "
        "summary, its template description and the trees drawn from its vocabulary share one; grammar "
        "trees that differ only in world values or numbers share one), whole families go to test until 5% "
        "is reached, and the benchmark's tasks are kept out by the leakage check.",
        "",
    ]
    return "\n".join(parts)
