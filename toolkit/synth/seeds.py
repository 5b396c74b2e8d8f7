"""Seeds from the real corpora: mined trees made clean v4, with their inferred palettes.

Two corpora are read from the folder the user gives (``../shared/corpus`` by
default), never copied:

* ``btgenbot-v1/bt_dataset.json``: 594 Alpaca records, GPT-3.5 summaries of
  mined v3 trees. Each tree is migrated to v4, cleaned (:func:`clean`), and
  validated against the palette inferred from it; its summary is kept only when
  it names the tree's own nodes (:func:`summary_matches`).
* ``tse-btcpp/*.xml``: the 595 mined trees themselves, handled the same way;
  they have no summary, so their structure is described by our templates and
  their node vocabulary feeds :class:`~toolkit.synth.grammar.InferredSampler`.

:func:`clean` gives the form every output tree of the dataset has: compact
nodes (``<Name .../>``), no comments, no ``<TreeNodesModel>``, the main tree
called ``MainTree`` and ``main_tree_to_execute`` only when there are several
trees. A seed's *family* is the set of its custom leaves: every variant of one
mined tree, and every tree drawn from its vocabulary, share it, so the grouped
split keeps them on one side.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import BtgenError, error
from ..generators.corpus import tokens
from ..infer import infer_palette
from ..migrate import migrate_text
from ..palette import Palette
from ..porttypes import is_blackboard_pointer
from ..tree.model import Document, Node, TreeDef
from ..tree.parse import parse_document
from ..tree.serialize import serialize
from ..verify.validator import ValidationOptions, validate_text

BTGENBOT = Path("btgenbot-v1") / "bt_dataset.json"
TSE = Path("tse-btcpp")
#: the largest mined tree kept (nodes over all its BehaviorTrees)
MAX_SEED_NODES = 40
#: the share of a tree's custom nodes a summary must name to be kept
SUMMARY_COVERAGE = 0.6
#: phrases of a summary that admits it does not know what the tree does
HEDGES = ("without further", "not provided", "challenging to", "unclear", "not specified", "cannot be determined",
          "difficult to")


@dataclass
class Seed:
    """One mined tree, clean, valid against ``palette`` (inferred from it)."""

    source: str
    name: str
    document: Document
    palette: Palette
    family: str
    summary: str | None = None
    #: custom leaf -> the distinct attribute sets the tree uses it with
    usages: dict[str, list[dict]] = field(default_factory=dict)

    @property
    def xml(self) -> str:
        return serialize(self.document)

    def custom(self) -> list[str]:
        return sorted(n for n in self.palette.nodes if not self.palette.nodes[n].builtin)


def _compact(node: Node) -> Node:
    attributes = dict(node.attributes)
    tag = node.tag
    if node.is_explicit:
        tag = attributes.pop("ID")
    attributes.pop("name", None)
    return Node(tag, attributes, [_compact(c) for c in node.children])


def clean(doc: Document) -> Document | None:
    """The dataset form of a migrated document, or None when it cannot be made so."""
    if doc.includes or doc.others or not doc.trees:
        return None
    main_id = doc.main_tree_id()
    if main_id is None:
        return None
    ids = [t.id or "MainTree" for t in doc.trees]
    rename = {main_id: "MainTree"} if main_id != "MainTree" and "MainTree" not in ids else {}

    def renamed(node: Node) -> Node:
        if node.is_subtree and node.type_id in rename:
            node = Node(node.tag, {**node.attributes, "ID": rename[node.type_id]}, node.children)
        return Node(node.tag, node.attributes, [renamed(c) for c in node.children])

    trees = []
    for tree in doc.trees:
        if tree.root is None:
            return None
        tree_id = rename.get(tree.id or main_id, tree.id or main_id)
        trees.append(TreeDef(tree_id, [renamed(_compact(tree.root))], {"ID": tree_id}))
    main_tree = rename.get(main_id, main_id)
    trees = _reachable(trees, main_tree)
    if trees is None:
        return None
    attributes = {"BTCPP_format": "4"}
    if len(trees) > 1:
        attributes["main_tree_to_execute"] = main_tree
    return Document(attributes, trees)


def _reachable(trees: list[TreeDef], main: str) -> list[TreeDef] | None:
    """The main tree first, then the trees it reaches in definition order; None if main is missing."""
    by_id = {t.id: t for t in trees}
    if main not in by_id:
        return None
    reached, todo = {main}, [main]
    while todo:
        for node, _ in by_id[todo.pop()].walk():
            if node.is_subtree and node.type_id in by_id and node.type_id not in reached:
                reached.add(node.type_id)
                todo.append(node.type_id)
    return [by_id[main]] + [t for t in trees if t.id in reached and t.id != main]


def family_of(palette: Palette, doc: Document) -> str:
    leaves = sorted(n for n, m in palette.nodes.items() if not m.builtin and m.kind in ("action", "condition"))
    key = ",".join(leaves) if leaves else serialize(doc)
    return "corpus-" + hashlib.sha1(key.encode()).hexdigest()[:12]


def usages(doc: Document, palette: Palette, max_literal: int = 24, max_literals: int = 2) -> dict[str, list[dict]]:
    """Custom leaf -> distinct attribute sets it is used with (short literals, at most ``max_literals``)."""
    found: dict[str, list[dict]] = {}
    for node, _ in doc.walk():
        model = palette.get(node.type_id or "")
        if node.is_subtree or model is None or model.builtin or node.children:
            continue
        attrs = node.port_attributes()
        if sum(1 for v in attrs.values() if not is_blackboard_pointer(v)) > max_literals:
            continue
        if any(not is_blackboard_pointer(v) and (len(v) > max_literal or "\n" in v or '"' in v)
               for v in attrs.values()):
            continue
        bucket = found.setdefault(node.type_id, [])
        if attrs not in bucket and len(bucket) < 4:
            bucket.append(attrs)
    return found


def seed_from_text(text: str, source: str, name: str, summary: str | None = None) -> Seed | None:
    """Migrate, clean, infer and validate one mined tree; None when it is not a usable seed."""
    try:
        migrated = migrate_text(text, source=name)
        if migrated.unmigrated:
            return None
        original = parse_document(migrated.text, source=name)
    except BtgenError:
        return None
    doc = clean(original)
    if doc is None:
        return None
    palette = infer_palette([original], name="inferred")
    xml = serialize(doc)
    size = sum(1 for _ in doc.walk())
    if size > MAX_SEED_NODES:
        return None
    custom = frozenset(n for n, m in palette.nodes.items() if not m.builtin)
    report = validate_text(xml, palette, options=ValidationOptions(actions=custom))
    if not report.valid:
        return None
    return Seed(source, name, doc, palette, family_of(palette, doc), summary, usages(doc, palette))


def summary_matches(summary: str, seed: Seed) -> bool:
    """Whether the summary names most of the tree's custom nodes (by their words)."""
    words = set(tokens(summary))
    names = seed.custom()
    if not names or len(summary) < 40 or any(h in summary.casefold() for h in HEDGES):
        return False
    named = sum(1 for n in names if set(tokens(n)) & words)
    return named / len(names) >= SUMMARY_COVERAGE


def _corpus_file(root: Path, relative: Path) -> Path:
    path = root / relative
    if not path.exists():
        raise BtgenError(error("D001", f"corpus not found: {path}", file=str(path)))
    return path


def btgenbot_seeds(corpus: Path, limit: int | None = None) -> tuple[list[Seed], int]:
    """(seeds whose summary matches their tree, number of records read); ``limit`` reads only the first ones."""
    path = _corpus_file(corpus, BTGENBOT)
    try:
        records = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise BtgenError(error("D001", f"cannot read {path}: {exc}", file=str(path))) from None
    if not isinstance(records, list):
        raise BtgenError(error("D001", f"{path} is not a JSON list of Alpaca records", file=str(path)))
    records = records[:limit] if limit is not None else records
    seeds = []
    for i, record in enumerate(records):
        if not isinstance(record, dict) or not isinstance(record.get("output"), str):
            continue
        summary = " ".join(str(record.get("input") or "").split())
        seed = seed_from_text(record["output"], "btgenbot-v1", f"bt_dataset.json#{i}", summary)
        if seed is not None and summary_matches(summary, seed):
            seeds.append(seed)
    return seeds, len(records)


def tse_seeds(corpus: Path, limit: int | None = None) -> tuple[list[Seed], int]:
    """(valid clean seeds, number of files read), in file-name order; ``limit`` reads only the first files."""
    folder = _corpus_file(corpus, TSE)
    files = sorted(folder.glob("*.xml"))[:limit]
    seeds = []
    for file in files:
        try:
            data = file.read_bytes()
        except OSError:
            continue
        seed = seed_from_text(data, "tse", file.name)
        if seed is not None:
            seeds.append(seed)
    return seeds, len(files)
