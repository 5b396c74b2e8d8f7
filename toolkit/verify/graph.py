"""Checks BT.CPP does not do: data flow, dead branches, size and depth.

These run after the BT.CPP-equivalent checks pass:

* G201 (warning) a ``{key}`` is read by an input port before any node earlier
  in tick order writes it (output ports, ``SetBlackboard``, ``Script``
  assignments, SubTree remappings), so it must come from outside the tree;
* G202 (error) an output port is bound to a literal, so BT.CPP's ``setOutput``
  fails at run time;
* G203 (warning) children after an always-succeeding child of a Fallback, or
  after an always-failing child of a Sequence, can never be ticked;
* G204 / G205 (error) the tree is deeper or larger than the configured limits;
* G207 (error) instead of G201 in the main tree when the caller says which keys the blackboard
  holds before the first tick (``ValidationOptions.blackboard_keys``) and the key is not one of
  them: the read then fails at run time (BT.CPP's ``getInput`` returns an error) whenever the
  node is ticked;
* G208 a ``{key}`` is written earlier in tick order, but not on every path that reaches the
  read (:mod:`toolkit.verify.flow`: a Fallback's later child runs when an earlier one failed,
  perhaps before it wrote): an error where G207 would be (the read can fail at run time), a
  warning otherwise (the key may also come from outside);
* G209 (warning) two leaves one right after the other, as sequences alone say (the last leaf of a
  sequence before, the first of a sequence after: :func:`toolkit.handover.ran_before`), that the
  palette's set-up pairs (``after``) say cannot follow each other (:mod:`toolkit.handover`): a
  second ``Pick`` while the first cube is held, a ``Stack`` right after a ``Place`` with nothing
  picked in between, a ``Place`` of another cube than the ``Pick`` before it;
* G210 (warning) an alternative that begins with the leaf the alternative before it began with
  (a Fallback's later child after a composite one, an IfThenElse's else branch after its then
  branch: :mod:`toolkit.alternatives`), so it only says that step again.

The call graph between trees is a networkx graph (cycles are the validator's
V108); data flow follows BT.CPP's pre-order tick order inside each tree.
"""

from __future__ import annotations

import re
from typing import Iterable

from ..alternatives import FALLBACKS, describe, repeated_starts
from ..errors import Diagnostic, error, warning
from ..handover import SEQUENCES, handover, leaf_text, ran_before, setups_of
from ..palette import NodeModel, Palette
from ..porttypes import blackboard_key
from ..tree.model import Document, Node
from .flow import LOOP, child_entry, kind_of, success_set

_ALWAYS_SUCCEEDS = {"AlwaysSuccess", "ForceSuccess"}
_ALWAYS_FAILS = {"AlwaysFailure", "ForceFailure"}
_SCRIPT_ASSIGN_RE = re.compile(r"(@?[A-Za-z_][A-Za-z0-9_]*)\s*(?::=|\+=|-=|\*=|/=|=(?!=))")


def _key(name: str) -> str:
    return name.lstrip("@")


def _model(palette: Palette, models: dict, type_id: str | None) -> NodeModel | None:
    if type_id is None:
        return None
    return palette.get(type_id) or models.get(type_id)


def node_reads_writes(node: Node, model: NodeModel | None) -> tuple[set[str], set[str]]:
    """Blackboard keys this node reads and writes (without following SubTrees)."""
    reads: set[str] = set()
    writes: set[str] = set()
    if node.is_subtree:
        for attr, value in node.port_attributes().items():
            key = blackboard_key(value)
            if key:
                writes.add(_key(key))  # direction unknown: a remapping may be written inside
        return reads, writes
    for attr, value in node.attributes.items():
        if attr.startswith("_") and attr != "_autoremap":
            for match in _SCRIPT_ASSIGN_RE.finditer(value):
                writes.add(_key(match.group(1)))
    if model is None:
        return reads, writes
    for attr, value in node.port_attributes().items():
        port = model.ports.get(attr)
        if port is None:
            continue
        key = attr if value == "=" else blackboard_key(value)
        if model.name == "SetBlackboard" and attr == "output_key":
            writes.add(_key(key or value))
            continue
        if model.name == "Script" and attr == "code":
            writes.update(_key(m.group(1)) for m in _SCRIPT_ASSIGN_RE.finditer(value))
            continue
        if key is None:
            continue
        if port.is_output:
            writes.add(_key(key))
        elif port.is_input:
            reads.add(_key(key))
    return reads, writes


def guaranteed_keys(root: Node, palette: Palette, models: dict, entry: frozenset = frozenset()) -> dict[int, frozenset]:
    """``id(node) -> keys`` certain to be written when the node starts, on every path (see ``flow``)."""
    starts: dict[int, frozenset] = {}

    def visit(node: Node, start: frozenset) -> frozenset:
        starts[id(node)] = start
        _, writes = node_reads_writes(node, _model(palette, models, node.type_id))
        if not node.children:
            return start | writes
        kind = kind_of(node.type_id)
        base = start | writes  # a loop writes its value before each tick of its child
        outs: list[frozenset] = []
        for child in node.children:
            outs.append(visit(child, child_entry(kind, base, outs)))
        return success_set(kind, start if kind == LOOP else base, outs)

    visit(root, entry)
    return starts


def check_document(doc: Document, palette: Palette, models: dict, options, main_tree: str | None) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    source = doc.source
    setups = setups_of([*models.values(), *palette.nodes.values()])
    provided: dict[str, set[str] | None] = {}
    for tree in doc.trees:
        for node, _ in tree.walk():
            if node.is_subtree:
                target = node.type_id
                if node.attributes.get("_autoremap", "false").lower() in ("true", "1"):
                    provided[target] = None  # sees every key of its parent
                elif provided.get(target, set()) is not None:
                    provided.setdefault(target, set()).update(node.port_attributes())
    for tree in doc.trees:
        tree_id = tree.id or "BehaviorTree"
        closed = tree_id == main_tree and options.blackboard_keys is not None
        if tree_id != main_tree and provided.get(tree_id, set()) is None:
            inputs: set[str] | None = None
        else:
            inputs = set(provided.get(tree_id) or ())
        if closed:
            inputs |= options.blackboard_keys
        written: set[str] = set()
        reported: set[str] = set()
        certain: dict[int, frozenset] = {}
        for top in tree.children:
            certain.update(guaranteed_keys(top, palette, models))
        before_of = {}
        for top in tree.children if setups else ():
            before_of.update(ran_before(top, lambda n: n.type_id, lambda n: n.children))
        starts = {}
        for top in tree.children:
            for parent, leaf in repeated_starts(top, lambda n: n.type_id, lambda n: n.children,
                                                lambda n: n.attributes):
                starts[id(leaf)] = parent.type_id
        count = 0
        for node, path in tree.walk():
            count += 1
            depth = path.count("/")
            if depth > options.max_depth:
                out.append(error("G204", f"nested {depth} deep, over the limit of {options.max_depth}",
                                 file=source, line=node.line, path=path))
                return out
            model = _model(palette, models, node.type_id)
            reads, writes = node_reads_writes(node, model)
            if inputs is not None:
                for key in sorted(reads - written - inputs - reported):
                    reported.add(key)
                    if closed:
                        out.append(error("G207", f"{{{key}}} is read before any node writes it, and the "
                                                 "blackboard does not hold it at the start",
                                         file=source, line=node.line, path=path))
                    else:
                        out.append(warning("G201", f"{{{key}}} is read before any node of tree {tree_id!r} "
                                                   "writes it", file=source, line=node.line, path=path))
                for key in sorted((reads & written) - certain.get(id(node), frozenset()) - inputs - reported):
                    reported.add(key)
                    message = (f"{{{key}}} is written earlier, but not on every path that reaches this read "
                               "(an earlier alternative may have failed before writing it)")
                    out.append((error if closed else warning)("G208", message, file=source, line=node.line,
                                                              path=path))
            written |= writes
            if model is not None and not node.is_subtree:
                for attr, value in node.port_attributes().items():
                    port = model.ports.get(attr)
                    if port is not None and port.direction == "output" and value != "=" and blackboard_key(value) is None:
                        out.append(error("G202", f"output port {model.name}.{attr} is bound to the literal {value!r}",
                                         file=source, line=node.line, path=path))
            out.extend(_unreachable(node, path, source))
            if setups:
                out.extend(_out_of_step(node, path, source, setups, before_of))
            out.extend(_repeated_start(node, path, source, starts))
        if count > options.max_nodes:
            out.append(error("G205", f"tree {tree_id!r} has {count} nodes, over the limit of {options.max_nodes}",
                             file=source, line=tree.line))
    return out


def _out_of_step(node: Node, path: str, source: str | None, setups, before_of: dict) -> Iterable[Diagnostic]:
    """G209 for a leaf that cannot follow the leaf that ran right before it (:func:`handover`;
    ``before_of`` is :func:`ran_before` of its tree, which reads that through sequences only)."""
    _, before = before_of.get(id(node), (None, None))
    if before is None or node.type_id is None or before.type_id is None:
        return ()
    wrong = handover(setups, (before.type_id, before.port_attributes()), (node.type_id, node.port_attributes()))
    if not wrong:
        return ()
    return [warning("G209", f"{wrong} (the palette's set-up pairs)", file=source, line=node.line, path=path)]


def _repeated_start(node: Node, path: str, source: str | None, starts: dict) -> Iterable[Diagnostic]:
    """G210 for a leaf that begins an alternative as the alternative before it began (``starts``:
    leaf id -> the parent's type, from :func:`repeated_starts`), named as the tree writes it."""
    if id(node) not in starts:
        return ()
    as_written = leaf_text("SubTree", {"ID": node.type_id, **node.port_attributes()}) if node.is_subtree \
        else leaf_text(node.type_id, node.port_attributes())
    return [warning("G210", describe(as_written, starts[id(node)]), file=source, line=node.line, path=path)]


def _unreachable(node: Node, path: str, source: str | None) -> Iterable[Diagnostic]:
    type_id = node.type_id
    if type_id in FALLBACKS:
        stoppers, outcome = _ALWAYS_SUCCEEDS, "always succeeds"
    elif type_id in SEQUENCES:
        stoppers, outcome = _ALWAYS_FAILS, "always fails"
    else:
        return ()
    for index, child in enumerate(node.children[:-1]):
        if child.type_id in stoppers:
            dead = len(node.children) - index - 1
            return (warning("G203", f"child {index + 1} ({child.type_id}) {outcome}, so the {dead} child"
                                    f"{'ren' if dead > 1 else ''} after it in {type_id} can never run",
                            file=source, line=child.line, path=path),)
    return ()
