"""Structural requirements: graph checks a task asks of a generated tree.

A task's ``structure`` is a list of one-key mappings. Each names a requirement
and the node it is about; a node pattern is ``{action: Name, port: value...}``
(ports given are literal values the node must carry):

``uses: PATTERN``                   such a node appears
``fallback_guards: PATTERN``         it has an alternative: it sits in a Fallback (or
                                     ReactiveFallback, AsyncFallback) before the last
                                     child, or in the first child of a RecoveryNode
``retry_around: PATTERN``            a RetryUntilSuccessful (num_attempts other than 1)
                                     or a RecoveryNode's first child encloses it
``recovers: PATTERN``                either of the two above
``reactive_check: PATTERN``          it is re-checked every tick: a ReactiveSequence or
                                     ReactiveFallback encloses it
``loop: PATTERN``                    a Repeat, RetryUntilSuccessful, KeepRunningUntilFailure,
                                     Loop* or WhileDoElse encloses it
``condition_before: {condition: PATTERN, action: PATTERN}``
                                     the condition is ticked (in document order) before the action
``order: [PATTERN, PATTERN, ...]``   the nodes appear in this document order

SubTrees are followed, so a requirement may be met inside one. This is the
automated counterpart of the paper's human "semantic correctness" judgement.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable

from ..tree.model import Document, Node

FALLBACKS = ("Fallback", "ReactiveFallback", "AsyncFallback")
REACTIVE = ("ReactiveSequence", "ReactiveFallback")
LOOPS = ("Repeat", "RetryUntilSuccessful", "KeepRunningUntilFailure", "LoopInt", "LoopDouble", "LoopString",
         "LoopBool", "WhileDoElse")
REQUIREMENTS = ("uses", "fallback_guards", "retry_around", "recovers", "reactive_check", "loop",
                "condition_before", "order")


class StructureError(ValueError):
    """A requirement that is not in the vocabulary or is malformed (a task mistake)."""


@dataclass
class Check:
    requirement: str
    args: Any
    ok: bool
    message: str

    def to_json(self) -> dict:
        return {"requirement": self.requirement, "args": self.args, "ok": self.ok, "message": self.message}


def _expanded(document: Document) -> list[tuple[Node, list[tuple[Node, int]]]]:
    """Pre-order nodes of the main tree with SubTrees expanded: (node, [(ancestor, child index)...])."""
    out: list[tuple[Node, list[tuple[Node, int]]]] = []
    main = document.main_tree_id()
    seen: set[str] = set()

    def visit(node: Node, ancestors: list[tuple[Node, int]], stack: tuple[str, ...]) -> None:
        out.append((node, ancestors))
        if node.is_subtree:
            tree_id = node.attributes.get("ID")
            definition = document.tree(tree_id) if tree_id else None
            if definition is not None and definition.root is not None and tree_id not in stack:
                visit(definition.root, ancestors + [(node, 0)], stack + (tree_id,))
            return
        for index, child in enumerate(node.children):
            visit(child, ancestors + [(node, index)], stack)

    definition = document.tree(main) if main else (document.trees[0] if document.trees else None)
    if definition is not None and definition.root is not None:
        seen.add(definition.id or "")
        visit(definition.root, [], (definition.id or "",))
    return out


def _pattern(raw: Any, what: str) -> dict:
    if isinstance(raw, str):
        return {"action": raw}
    if not isinstance(raw, dict) or "action" not in raw and "condition" not in raw:
        raise StructureError(f"{what}: a node pattern is {{action: Name, port: value...}}, got {raw!r}")
    pattern = dict(raw)
    pattern["action"] = pattern.pop("action", None) or pattern.pop("condition")
    return pattern


def matches(node: Node, pattern: dict) -> bool:
    if node.type_id != pattern["action"]:
        return False
    return all(node.attributes.get(k) == str(v) for k, v in pattern.items() if k != "action")


def _describe(pattern: dict) -> str:
    ports = ", ".join(f"{k}={v}" for k, v in pattern.items() if k != "action")
    return f"{pattern['action']}({ports})" if ports else pattern["action"]


def _encloses(ancestors: list[tuple[Node, int]], test) -> bool:
    return any(test(parent, index) for parent, index in ancestors)


def _guarded(parent: Node, index: int) -> bool:
    if parent.type_id in FALLBACKS:
        return len(parent.children) >= 2 and index < len(parent.children) - 1
    return parent.type_id == "RecoveryNode" and index == 0


def _retried(parent: Node, index: int) -> bool:
    if parent.type_id == "RetryUntilSuccessful":
        return parent.attributes.get("num_attempts", "1") not in ("0", "1")
    return parent.type_id == "RecoveryNode" and index == 0


def check_structure(document: Document, requirements: Iterable[dict]) -> list[Check]:
    """Evaluate each requirement on the tree; malformed requirements raise :class:`StructureError`."""
    nodes = _expanded(document)
    checks: list[Check] = []
    for requirement in requirements:
        if not isinstance(requirement, dict) or len(requirement) != 1:
            raise StructureError(f"a structural requirement is a one-key mapping, got {requirement!r}")
        (name, args), = requirement.items()
        if name not in REQUIREMENTS:
            raise StructureError(f"unknown structural requirement {name!r}; known: {', '.join(REQUIREMENTS)}")
        checks.append(_check(name, args, nodes))
    return checks


def validate_requirements(requirements: Iterable[dict]) -> None:
    """Raise :class:`StructureError` for a malformed list (used when a task is loaded)."""
    check_structure(Document(), requirements)


def _check(name: str, args: Any, nodes) -> Check:
    if name == "order":
        if not isinstance(args, list) or len(args) < 2:
            raise StructureError("order: needs a list of at least two node patterns")
        patterns = [_pattern(p, name) for p in args]
        position = 0
        for node, _ in nodes:
            if position < len(patterns) and matches(node, patterns[position]):
                position += 1
        ok = position == len(patterns)
        names = " then ".join(_describe(p) for p in patterns)
        return Check(name, args, ok, f"{names}: {'in order' if ok else 'not found in this order'}")
    if name == "condition_before":
        if not isinstance(args, dict) or "condition" not in args or "action" not in args:
            raise StructureError("condition_before: needs {condition: PATTERN, action: PATTERN}")
        condition, action = _pattern(args["condition"], name), _pattern(args["action"], name)
        first_condition = next((i for i, (n, _) in enumerate(nodes) if matches(n, condition)), None)
        first_action = next((i for i, (n, _) in enumerate(nodes) if matches(n, action)), None)
        ok = first_condition is not None and first_action is not None and first_condition < first_action
        return Check(name, args, ok, f"{_describe(condition)} {'is' if ok else 'is not'} checked before "
                                     f"{_describe(action)}")
    pattern = _pattern(args, name)
    found = [(node, ancestors) for node, ancestors in nodes if matches(node, pattern)]
    if not found:
        return Check(name, args, False, f"no {_describe(pattern)} in the tree")
    tests = {
        "uses": lambda ancestors: True,
        "fallback_guards": lambda ancestors: _encloses(ancestors, _guarded),
        "retry_around": lambda ancestors: _encloses(ancestors, _retried),
        "recovers": lambda ancestors: _encloses(ancestors, lambda p, i: _guarded(p, i) or _retried(p, i)),
        "reactive_check": lambda ancestors: _encloses(ancestors, lambda p, i: p.type_id in REACTIVE),
        "loop": lambda ancestors: _encloses(ancestors, lambda p, i: p.type_id in LOOPS),
    }
    ok = any(tests[name](ancestors) for _, ancestors in found)
    verbs = {"uses": "is used", "fallback_guards": "has a fallback", "retry_around": "is retried",
             "recovers": "has a recovery", "reactive_check": "is re-checked reactively", "loop": "is in a loop"}
    return Check(name, args, ok, f"{_describe(pattern)} {verbs[name] if ok else 'found but ' + verbs[name].replace('is ', 'is not ').replace('has a', 'has no')}")
