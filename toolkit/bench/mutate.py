"""Plausible wrong trees: the mutants a benchmark task must reject.

A task discriminates only if the mistakes a generator is likely to make fail
it. From a task's reference tree this module derives, deterministically:

``drop_step``        one child of a Sequence-like node removed
``swap_steps``       two adjacent children of a Sequence-like node swapped
``wrong_parameter``  one world-bound literal (location, door, object, place...)
                     replaced by another value the world allows
``remove_recovery``  a Fallback, RetryUntilSuccessful, RecoveryNode or
                     ReactiveFallback replaced by its first child
``always_success``   the trivial tree ``<AlwaysSuccess/>``

Mutants that the validator rejects are dropped (a generator's invalid output
is caught before it runs, not by the task), as are duplicates. The kill rate
is the share of mutants whose episode does not succeed.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Iterator

from ..palette import Palette
from ..tree.model import Document, Node
from ..tree.parse import parse_document
from ..tree.serialize import serialize

SEQUENCES = ("Sequence", "SequenceWithMemory", "ReactiveSequence", "AsyncSequence", "PipelineSequence")
RECOVERIES = ("Fallback", "ReactiveFallback", "AsyncFallback", "RetryUntilSuccessful", "RecoveryNode")
KINDS = ("drop_step", "swap_steps", "wrong_parameter", "remove_recovery", "always_success")
WORLD_TYPES_SKIPPED = ("string", "int", "unsigned", "double", "bool", "NodeStatus", "any", "enum")


@dataclass
class Mutant:
    kind: str
    description: str
    xml: str


def _positions(document: Document) -> list[tuple[int, list[int]]]:
    """(tree index, child-index path) of every node, in document order."""
    out = []
    for tree_index, tree in enumerate(document.trees):
        def visit(node: Node, path: list[int]) -> None:
            out.append((tree_index, path))
            for index, child in enumerate(node.children):
                visit(child, path + [index])
        for index, root in enumerate(tree.children):
            visit(root, [index])
    return out


def _node_at(document: Document, tree_index: int, path: list[int]) -> Node:
    node = document.trees[tree_index].children[path[0]]
    for index in path[1:]:
        node = node.children[index]
    return node


def _replace(document: Document, tree_index: int, path: list[int], new: Node) -> None:
    if len(path) == 1:
        document.trees[tree_index].children[path[0]] = new
        return
    parent = _node_at(document, tree_index, path[:-1])
    parent.children[path[-1]] = new


def mutants(xml: str, palette: Palette, limit_per_kind: int = 4) -> list[Mutant]:
    """Mutants of a reference tree, at most ``limit_per_kind`` of each kind, valid under ``palette``."""
    from ..verify.validator import ValidationOptions, validate_text

    original = parse_document(xml)
    seen = {serialize(original)}
    out: list[Mutant] = []
    counts = {kind: 0 for kind in KINDS}
    for kind, description, document in _candidates(original, palette):
        if counts[kind] >= limit_per_kind:
            continue
        text = serialize(document)
        if text in seen:
            continue
        seen.add(text)
        if not validate_text(text, palette, options=ValidationOptions(graph_checks=False)).valid:
            continue
        counts[kind] += 1
        out.append(Mutant(kind, description, text))
    return out


def _candidates(original: Document, palette: Palette) -> Iterator[tuple[str, str, Document]]:
    positions = _positions(original)
    for tree_index, path in positions:
        node = _node_at(original, tree_index, path)
        if node.type_id in SEQUENCES and len(node.children) >= 2:
            for index, child in enumerate(node.children):
                document = copy.deepcopy(original)
                _node_at(document, tree_index, path).children.pop(index)
                yield "drop_step", f"drop {child.label} from {node.label}", document
    for tree_index, path in positions:
        node = _node_at(original, tree_index, path)
        if node.type_id in SEQUENCES and len(node.children) >= 2:
            for index in range(len(node.children) - 1):
                document = copy.deepcopy(original)
                children = _node_at(document, tree_index, path).children
                children[index], children[index + 1] = children[index + 1], children[index]
                yield ("swap_steps", f"swap {node.children[index].label} and {node.children[index + 1].label}",
                       document)
    for tree_index, path in positions:
        node = _node_at(original, tree_index, path)
        model = palette.get(node.type_id) if node.type_id else None
        if model is None or model.builtin:
            continue
        for port_name, value in node.attributes.items():
            port = model.ports.get(port_name)
            if port is None or not port.is_input or port.type in WORLD_TYPES_SKIPPED or not port.values:
                continue
            others = [v for v in port.values if v != value]
            if value not in port.values or not others:
                continue
            # a deterministic choice: the next allowed value after the right one
            replacement = port.values[(port.values.index(value) + 1) % len(port.values)]
            if replacement == value:
                continue
            document = copy.deepcopy(original)
            _node_at(document, tree_index, path).attributes[port_name] = replacement
            yield "wrong_parameter", f"{node.label}: {port_name}={replacement} instead of {value}", document
    for tree_index, path in positions:
        node = _node_at(original, tree_index, path)
        if node.type_id in RECOVERIES and node.children:
            document = copy.deepcopy(original)
            _replace(document, tree_index, path, copy.deepcopy(node.children[0]))
            yield "remove_recovery", f"{node.label} replaced by its first child", document
    trivial = copy.deepcopy(original)
    main = trivial.tree(trivial.main_tree_id()) if trivial.main_tree_id() else trivial.trees[0]
    main.children = [Node("AlwaysSuccess")]
    trivial.trees = [main]
    yield "always_success", "a tree that only returns SUCCESS", trivial
