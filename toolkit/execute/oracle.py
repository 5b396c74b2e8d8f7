"""BehaviorTree.CPP itself, through ``behaviortreepy``, as the reference for our executor.

``behaviortreepy`` binds BT.CPP 4.8.2 and can only register leaves without
ports, so :func:`run_scripted_btcpp` rewrites each scripted node into a
port-less ``<BtgenStub name=...>`` (keeping its ``_skipIf``-style attributes)
registered as a stateful action whose callbacks follow the same outcome
letters. Everything else in the tree -- built-in controls, decorators,
scripts, blackboard nodes -- is BT.CPP's own code. 4.8.2 differs from 4.10 in
the control-flow nodes only by lacking TryCatch, so trees that use it cannot
be compared.
"""

from __future__ import annotations

from typing import Mapping

from ..tree.model import Document, Node
from ..tree.parse import parse_document
from ..tree.serialize import serialize
from .scripted import check_outcomes
from .ticktest import TICK_MODES, TickLine

STUB_TYPE = "BtgenStub"
NOT_IN_ORACLE = frozenset({"TryCatch"})


def available() -> bool:
    try:
        import behaviortreepy  # noqa: F401
    except ImportError:
        return False
    return True


def stub_document(document: Document, names) -> Document:
    """A copy of ``document`` in which every node named in ``names`` is a port-less stub."""
    names = set(names)

    def rewrite(node: Node) -> Node:
        name = node.attributes.get("name")
        if name in names:
            kept = {k: v for k, v in node.attributes.items() if k.startswith("_") and k != "_autoremap"}
            return Node(STUB_TYPE, {"name": name, **kept}, [], node.line)
        return Node(node.tag, dict(node.attributes), [rewrite(c) for c in node.children], node.line)

    from dataclasses import replace

    trees = [replace(t, children=[rewrite(c) for c in t.children]) for t in document.trees]
    return replace(document, trees=trees, models={})


def run_scripted_btcpp(xml: str | Document, outcomes: Mapping[str, str], ticks: int,
                       mode: str = "exactly") -> list[TickLine]:
    """The same lines as :func:`~.ticktest.run_scripted`, computed by BT.CPP."""
    import behaviortreepy as bt

    if mode not in TICK_MODES:
        raise ValueError(f"unknown mode {mode!r}")
    outcomes = check_outcomes(outcomes)
    document = parse_document(xml) if isinstance(xml, str) else xml
    text = serialize(stub_document(document, outcomes))
    statuses = {"S": bt.NodeStatus.SUCCESS, "F": bt.NodeStatus.FAILURE, "R": bt.NodeStatus.RUNNING,
                "K": bt.NodeStatus.SKIPPED}
    cursor = {name: 0 for name in outcomes}
    events: list[str] = []

    def step(node):
        name = node.name()
        letters = outcomes[name]
        letter = letters[min(cursor[name], len(letters) - 1)]
        cursor[name] += 1
        events.append(f"{name}={letter}")
        return statuses[letter]

    def halted(node):
        events.append(f"{node.name()}:halt")

    if ticks <= 0:
        # Not even built: BT.CPP halts every node when a tree is destroyed, running each
        # ``_onHalted`` script, and a script that throws there (a key no tick has created
        # yet) aborts the process.
        return []
    factory = bt.BehaviorTreeFactory()
    factory.register_simple_stateful_action(STUB_TYPE, step, step, halted)
    try:
        tree = factory.create_tree_from_text(text)
    except RuntimeError as error:
        return [TickLine(0, error=str(error))]
    tick = tree.tick_exactly_once if mode == "exactly" else tree.tick_once
    lines: list[TickLine] = []
    try:
        for number in range(1, ticks + 1):
            try:
                status = tick()
            except RuntimeError as error:
                lines.append(TickLine(number, error=str(error)))
                return lines
            name = str(status).split(".")[-1]
            lines.append(TickLine(number, name, list(events)))
            events.clear()
            if name in ("SUCCESS", "FAILURE"):
                break
    finally:
        del tree  # a BT.CPP tree must not outlive its factory
    return lines
