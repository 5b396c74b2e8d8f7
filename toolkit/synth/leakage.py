"""The leakage check: no benchmark task may be in the training data.

Two kinds of finding, against every task of ``specs/tasks``:

* ``tree``: a sample's tree is the task's reference tree, compared in canonical
  form (compact nodes, no ``name`` attributes, tree IDs numbered in order of
  definition, no whitespace), so renaming ``MainTree`` does not hide a copy;
* ``description``: a sample's description shares a run of :data:`NGRAM` words
  (lower-cased, punctuation dropped) with the task's description.

The pipeline drops candidates that would be findings while it samples, and
then runs the check on everything it is about to write: any finding fails the
build (D002). A planted copy of a task is caught by the tests.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping

from ..errors import BtgenError
from ..generators.prompt import parse_alpaca_input
from ..tree.model import Document, Node, TreeDef
from ..tree.parse import parse_document
from ..tree.serialize import serialize

NGRAM = 8


@dataclass(frozen=True)
class Finding:
    record: str
    task: str
    kind: str
    detail: str

    def to_dict(self) -> dict:
        return {"record": self.record, "task": self.task, "kind": self.kind, "detail": self.detail}


def words(text: str) -> list[str]:
    return re.findall(r"[a-z0-9]+", text.casefold())


def ngrams(text: str, n: int = NGRAM) -> set[tuple[str, ...]]:
    w = words(text)
    return {tuple(w[i:i + n]) for i in range(len(w) - n + 1)}


def canonical_tree(xml: str) -> str | None:
    """The canonical text of a tree, or None when it does not parse."""
    try:
        doc = parse_document(xml)
    except BtgenError:
        return None
    order = [t.id or "BehaviorTree" for t in doc.trees]
    main = doc.main_tree_id() or (order[0] if order else "")
    if main in order:
        order.remove(main)
        order.insert(0, main)
    ids = {tree_id: f"T{i}" for i, tree_id in enumerate(order)}

    def canon(node: Node) -> Node:
        attributes = {k: v for k, v in node.attributes.items() if k != "name"}
        tag = node.tag
        if node.is_explicit:
            tag = attributes.pop("ID")
        if node.is_subtree and attributes.get("ID") in ids:
            attributes["ID"] = ids[attributes["ID"]]
        return Node(tag, dict(sorted(attributes.items())), [canon(c) for c in node.children])

    trees = sorted((TreeDef(ids.get(t.id or "BehaviorTree"), [canon(c) for c in t.children],
                            {"ID": ids.get(t.id or "BehaviorTree", "")}) for t in doc.trees), key=lambda t: t.id)
    text = serialize(Document({}, trees))
    return " ".join(text.split())


class BenchmarkIndex:
    """The benchmark's descriptions (as n-grams) and reference trees (canonical)."""

    def __init__(self, tasks: Mapping[str, tuple[str, str | None]], n: int = NGRAM):
        self.n = n
        self.trees: dict[str, str] = {}
        self.grams: dict[tuple[str, ...], str] = {}
        for task_id, (description, reference) in sorted(tasks.items()):
            for gram in sorted(ngrams(description, n)):
                self.grams.setdefault(gram, task_id)
            if reference:
                canonical = canonical_tree(reference)
                if canonical:
                    self.trees.setdefault(canonical, task_id)

    @classmethod
    def from_tasks(cls, folder: Path | None = None) -> "BenchmarkIndex":
        from ..sim.task import load_task, tasks_dir

        folder = folder or tasks_dir()
        tasks = {}
        for file in sorted(Path(folder).glob("*.yaml")):
            task = load_task(file)
            path = task.reference_path()
            reference = path.read_text(encoding="utf-8") if path is not None and path.is_file() else None
            tasks[task.id] = (task.description, reference)
        return cls(tasks)

    def check(self, record_id: str, description: str, output: str) -> list[Finding]:
        found = []
        for gram in sorted(ngrams(description, self.n)):
            task = self.grams.get(gram)
            if task is not None:
                found.append(Finding(record_id, task, "description", " ".join(gram)))
                break
        canonical = canonical_tree(output)
        if canonical is not None and canonical in self.trees:
            found.append(Finding(record_id, self.trees[canonical], "tree", "identical to the reference tree"))
        return found

    def check_records(self, records: Iterable[Mapping]) -> list[Finding]:
        """Findings over Alpaca records (description taken from ``input``)."""
        found = []
        for i, record in enumerate(records):
            description, _ = parse_alpaca_input(str(record.get("input", "")))
            found += self.check(str(record.get("id", i)), description, str(record.get("output", "")))
        return found
