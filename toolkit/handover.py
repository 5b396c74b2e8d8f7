"""What one step hands the next: the palette's set-up pairs (``after``) read as a one-handed robot.

A palette says ``Place`` and ``Stack`` come after a ``Pick`` of the same ``object`` (their
``after: {Pick: [object]}``). Read as what the gripper holds, that pair says more about two steps
written one right after the other in a sequence:

* a set-up whose shared ports a later step takes (``Pick``: it *holds* something) does not come
  right after another of its name: the first cube is still in the gripper (:func:`holds`);
* a step that takes what its set-up holds (``Place``, ``Stack``: :func:`takes`) does not come
  right after another that took it: nothing is held any more;
* right after its set-up, a step takes the set-up's value in each shared port (``Place
  object="red_small"`` after ``Pick object="red_small"``).

A set-up that shares no port (``GoToDock`` before ``Charge``, ``MoveTo`` before ``OpenDoor``)
holds nothing, so waypoints may follow one another. "One right after the other" reads through
sequences (:func:`ran_before`): a sequence's last leaf ran last, and its first runs right after
what ran before it. Only literal values are compared; a
``{key}`` pointer may name anything. The decoder's repeat guard refuses these pairs while it
writes (:mod:`toolkit.model.repeats`) and the validator warns about them in any tree (G209,
:mod:`toolkit.verify.graph`); both read them here.
"""

from __future__ import annotations

from typing import Callable, Mapping

#: step name -> its set-up step -> the ports they share (a palette's ``after`` for each node that has one)
Setups = Mapping[str, Mapping[str, tuple]]

#: controls that tick their children in turn and succeed only when every one has: what ran right
#: before a leaf is read through them (:func:`ran_before`), and a leaf repeating its previous
#: sibling under one re-does the same thing (:mod:`toolkit.model.repeats`, which the guards import it from)
SEQUENCES = frozenset({"Sequence", "ReactiveSequence", "SequenceWithMemory", "AsyncSequence"})


def setups_of(nodes) -> dict[str, dict]:
    """The set-up pairs of ``nodes`` (palette node models, or anything with ``name`` and ``after``)."""
    return {node.name: dict(node.after) for node in nodes if getattr(node, "after", None)}


def holds(setups: Setups, name: str) -> bool:
    """Does a step ``name`` leave something a later step takes: is it the set-up of some step with
    a shared port?"""
    return any(shared for pairs in setups.values() for step, shared in pairs.items() if step == name)


def takes(setups: Setups, name: str) -> frozenset:
    """The set-ups whose held value a step ``name`` takes (``Place``: ``{"Pick"}``); after it nothing
    of theirs is held."""
    return frozenset(step for step, shared in setups.get(name, {}).items() if shared)


def follows(setups: Setups, before: str, name: str) -> str | None:
    """Why a step ``name`` cannot come right after a step ``before`` in a sequence whatever their
    ports say, or None."""
    if name == before and holds(setups, name):
        return "while what that one took is still held"
    if takes(setups, name) & takes(setups, before):
        return "which left nothing held"
    return None


def ran_before(root, tag_of: Callable, children_of: Callable) -> dict:
    """``id(leaf) -> (leaf, the leaf that ran right before it)`` for each leaf of ``root`` whose predecessor
    sequences alone fix: the leaf before it in a sequence, the leaf a sequence before it ran last (a
    sequence succeeds only when every child has), and, for a sequence's first leaf, the leaf that ran
    before that sequence. Under a Fallback or a decorator which leaf ran last depends on how things
    went, so the chain starts again there. ``tag_of`` and ``children_of`` read the tree at hand (the
    validator's nodes, an XML element); a node without children counts as a leaf. The leaf itself
    is kept beside its id, so the id stays its own while the map lives (lxml makes a new proxy,
    perhaps at the same address, for an element nobody holds)."""
    found: dict = {}

    def walk(node, before):
        children = children_of(node)
        if not children:
            if before is not None:
                found[id(node)] = (node, before)
            return node
        if tag_of(node) not in SEQUENCES:
            for child in children:
                walk(child, None)
            return None
        for child in children:
            before = walk(child, before)
        return before

    walk(root, None)
    return found


def leaf_text(name: str, attributes: Mapping) -> str:
    """A leaf as a tree writes it (``<Pick object="red_small"/>``), for messages a user reads."""
    ports = "".join(f' {port}="{value}"' for port, value in dict(attributes).items())
    return f"<{name}{ports}/>"


def _literal(value) -> bool:
    return bool(value) and not str(value).startswith("{")


def handover(setups: Setups, before: tuple[str, Mapping], step: tuple[str, Mapping]) -> str | None:
    """What is wrong with ``step`` (name, attributes) written right after ``before`` in a sequence,
    as a sentence, or None."""
    (before_name, before_attributes), (name, attributes) = before, step
    said = leaf_text(name, attributes)
    reason = follows(setups, before_name, name)
    if reason:
        return f"{said} comes right after {leaf_text(before_name, before_attributes)}, {reason}"
    for port in setups.get(name, {}).get(before_name, ()):
        held, taken = before_attributes.get(port), attributes.get(port)
        if _literal(held) and _literal(taken) and held != taken:
            return f'{said} does not take {port}="{held}" from the {before_name} before it'
    return None
