"""Text and tree metrics of predicted trees against reference trees.

* ROUGE-1, ROUGE-2, ROUGE-L and ROUGE-Lsum F1 (Google's ``rouge-score``
  package, its default tokenizer, Porter stemming off), averaged over pairs;
* corpus BLEU (``sacrebleu``, its default ``13a`` tokenizer);
* node-type F1: the multiset of node types (SubTrees by ID) of the predicted
  tree against the reference's, micro-averaged over pairs; a prediction that
  does not parse scores 0;
* tree edit distance (Zhang-Shasha, the ``zss`` package, unit costs) between
  the main trees with SubTrees expanded, nodes labelled by type and their port
  attributes; also normalized by the larger tree's size. A prediction that
  does not parse is at the distance of the whole reference tree.

All scores are percentages except the distances. These are the BTGenBot-2
paper's preliminary metrics (ROUGE and BLEU) plus two that see the tree rather
than its text.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from ..errors import BtgenError, error
from ..tree.extract import extract_candidate
from ..tree.model import Document, Node
from ..tree.parse import parse_document

MAX_EXPANSION = 16


def _parse(text: str) -> Document | None:
    extraction = extract_candidate(text or "")
    if extraction.xml is None:
        return None
    try:
        return parse_document(extraction.xml)
    except BtgenError:
        return None


def node_type_counts(doc: Document) -> Counter:
    return Counter(("SubTree:" + (n.type_id or "")) if n.is_subtree else (n.type_id or n.tag) for n, _ in doc.walk())


def node_type_f1(predicted: Document | None, reference: Document) -> tuple[int, int, int]:
    """(matched, predicted, reference) node-type counts of one pair."""
    ref = node_type_counts(reference)
    if predicted is None:
        return 0, 0, sum(ref.values())
    pred = node_type_counts(predicted)
    return sum((pred & ref).values()), sum(pred.values()), sum(ref.values())


@dataclass
class LabelledNode:
    label: str
    children: list["LabelledNode"]


def labelled_tree(doc: Document) -> LabelledNode | None:
    """The main tree with SubTrees expanded, each node labelled ``Type(port=value, ...)``."""
    main = doc.tree(doc.main_tree_id() or "")
    if main is None or main.root is None:
        return None

    def convert(node: Node, depth: int) -> LabelledNode:
        ports = ",".join(f"{k}={v}" for k, v in sorted(node.port_attributes().items()))
        label = f"{node.type_id or node.tag}({ports})"
        children = [convert(c, depth) for c in node.children]
        if node.is_subtree and depth < MAX_EXPANSION:
            tree = doc.tree(node.type_id or "")
            if tree is not None and tree.root is not None:
                children = [convert(tree.root, depth + 1)]
        return LabelledNode(label, children)

    return convert(main.root, 0)


def tree_size(node: LabelledNode | None) -> int:
    return 0 if node is None else 1 + sum(tree_size(c) for c in node.children)


def tree_edit_distance(a: LabelledNode | None, b: LabelledNode | None) -> int:
    """Zhang-Shasha distance with unit insert, delete and relabel costs."""
    if a is None or b is None:
        return tree_size(a) + tree_size(b)
    import zss

    return int(zss.simple_distance(a, b, get_children=lambda n: n.children, get_label=lambda n: n.label,
                                   label_dist=lambda x, y: 0 if x == y else 1))


def evaluate(predictions: Sequence[str], references: Sequence[str]) -> dict:
    """All metrics over aligned lists of predicted and reference tree texts."""
    if len(predictions) != len(references):
        raise BtgenError(error("D005", f"{len(predictions)} predictions for {len(references)} references"))
    if not references:
        raise BtgenError(error("D004", "no references"))
    import sacrebleu
    from rouge_score import rouge_scorer

    scorer = rouge_scorer.RougeScorer(["rouge1", "rouge2", "rougeL", "rougeLsum"], use_stemmer=False)
    rouge = Counter()
    matched = predicted_total = reference_total = 0
    distances, normalized = [], []
    unparsable = 0
    for prediction, reference in zip(predictions, references):
        scores = scorer.score(reference, prediction)
        for key, value in scores.items():
            rouge[key] += value.fmeasure
        ref_doc = _parse(reference)
        if ref_doc is None:
            raise BtgenError(error("D004", "a reference tree does not parse"))
        pred_doc = _parse(prediction)
        unparsable += pred_doc is None
        m, p, r = node_type_f1(pred_doc, ref_doc)
        matched, predicted_total, reference_total = matched + m, predicted_total + p, reference_total + r
        a = labelled_tree(pred_doc) if pred_doc is not None else None
        b = labelled_tree(ref_doc)
        distance = tree_edit_distance(a, b)
        distances.append(distance)
        normalized.append(distance / max(tree_size(a), tree_size(b), 1))
    n = len(references)
    precision = matched / predicted_total if predicted_total else 0.0
    recall = matched / reference_total if reference_total else 0.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    bleu = sacrebleu.corpus_bleu(list(predictions), [list(references)])
    return {
        "count": n,
        "rouge1": 100 * rouge["rouge1"] / n,
        "rouge2": 100 * rouge["rouge2"] / n,
        "rougeL": 100 * rouge["rougeL"] / n,
        "rougeLsum": 100 * rouge["rougeLsum"] / n,
        "bleu": float(bleu.score),
        "node_type_precision": 100 * precision,
        "node_type_recall": 100 * recall,
        "node_type_f1": 100 * f1,
        "tree_edit_distance": sum(distances) / n,
        "tree_edit_distance_normalized": sum(normalized) / n,
        "unparsable": unparsable,
    }


def _texts(path: Path, what: str) -> list[tuple[str | None, str]]:
    """(id, text) pairs from a JSONL file of records, a JSON list, or a folder of XML files."""
    try:
        if path.is_dir():
            return [(p.stem, p.read_text(encoding="utf-8")) for p in sorted(path.glob("*.xml"))]
        raw = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise BtgenError(error("D004", f"cannot read {what} {path}: {exc.strerror or exc}", file=str(path)))
    try:
        if raw.lstrip().startswith("["):
            items = json.loads(raw)
        else:
            items = [json.loads(line) for line in raw.splitlines() if line.strip()]
    except json.JSONDecodeError as exc:
        raise BtgenError(error("D004", f"{what} is not JSON lines: {exc.msg}", file=str(path), line=exc.lineno))
    out = []
    for i, item in enumerate(items):
        if isinstance(item, str):
            out.append((None, item))
            continue
        if not isinstance(item, dict):
            raise BtgenError(error("D004", f"{what} record {i + 1} is not an object", file=str(path), line=i + 1))
        text = next((item[k] for k in ("output", "prediction", "text", "xml") if isinstance(item.get(k), str)), None)
        if text is None:
            raise BtgenError(error("D004", f"{what} record {i + 1} has no \"output\" text", file=str(path),
                                   line=i + 1))
        out.append((None if item.get("id") is None else str(item["id"]), text))
    return out


def load_pairs(predictions: Path, references: Path) -> tuple[list[str], list[str]]:
    """Aligned texts: by ``id`` when every prediction has one that a reference has, else by order."""
    preds, refs = _texts(predictions, "predictions"), _texts(references, "references")
    ref_ids = {i: t for i, t in refs if i is not None}
    if preds and all(i is not None and i in ref_ids for i, _ in preds):
        if len(preds) != len(refs):
            raise BtgenError(error("D005", f"{len(preds)} predictions for {len(refs)} references"))
        return [t for _, t in preds], [ref_ids[i] for i, _ in preds]
    if len(preds) != len(refs):
        raise BtgenError(error("D005", f"{len(preds)} predictions for {len(refs)} references", file=str(predictions)))
    return [t for _, t in preds], [t for _, t in refs]
