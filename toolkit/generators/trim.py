"""Stop a tree where the description stops: drop what the small model adds after it has said everything.

The embedded model often writes the right tree and then goes on. Of its 31 wrong zero-shot trees
on the benchmark, several are a correct tree plus a trailing step under the top sequence that
goes somewhere already visited (``nav-medium-07``: a search over the three rooms, then one more
``MoveTo room_101``; ``manip-medium-06``: the guarded stack, then a ``Pick`` of the cube it has
just stacked). The extra step costs the time limit or undoes the goal.

:func:`trim_after_coverage` reads only the prompt (the description and the values its action
list offers), like grounding (:mod:`toolkit.generators.coverage`): once the top sequence's
children have used every value the description names, each as many times as it names it, later
children that use a world value are dropped. Children with no world value stay (``OpenGripper``
after carrying the cube over the bin). Nothing is trimmed when the description asks for
repetition ("twice", "again", "until", "every", ...), when it names no value, or when the top
node is not a sequence. A child that holds the tree's only element of one of ``keep`` (the
actions the cover guard made the tree use, :mod:`toolkit.model.cover`) stays: trimming it
would undo the guard (``manip-medium-07`` one-shot: the ``Pick`` the guard added after the
fallback that places the cube was dropped as a step after every named value).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Sequence

from ..errors import BtgenError
from ..model.repeats import SEQUENCES
from .coverage import mention_positions, named_values, offered_values, use_counts

#: words that ask for more uses of a place or an object than the description names it
REPETITION = re.compile(r"\b(twice|thrice|again|times|repeat\w*|laps?|rounds?|until|keep\w*|every|each|"
                        r"loop\w*|back and forth|in turn|over and over|whenever|as long as)\b", re.I)


@dataclass
class Trimmed:
    """The tree text after trimming, and the dropped children (their start tags) in document order."""

    text: str
    dropped: list[str] = field(default_factory=list)


def trim_after_coverage(tree: str, description: str, actions: Sequence, keep: Sequence[str] = ()) -> Trimmed:
    """``tree`` without the top sequence's children that come after it has used every named value
    (each as often as ``description`` names it) and that use a world value themselves, unless one
    holds the only element of an action named in ``keep``."""
    if REPETITION.search(description):
        return Trimmed(tree)
    named = named_values(description, actions)
    if not named:
        return Trimmed(tree)
    needed = {value: len(mention_positions(description, value)) for value in named}
    from lxml import etree

    from ..tree.xmlsafe import parse_xml

    try:
        root = parse_xml(tree)
    except BtgenError:
        return Trimmed(tree)
    main = root.find("BehaviorTree")
    top = next((child for child in main if isinstance(child.tag, str)), None) if main is not None else None
    if top is None or top.tag not in SEQUENCES:
        return Trimmed(tree)
    children = [child for child in top if isinstance(child.tag, str)]
    world = offered_values(actions)
    said = dict.fromkeys(named, 0)
    for i, child in enumerate(children):
        for value, count in use_counts(etree.tostring(child, encoding="unicode"), named).items():
            said[value] += count
        if all(said[value] >= needed[value] for value in named):
            later = children[i + 1:]
            break
    else:
        return Trimmed(tree)
    drop = [child for child in later
            if any(use_counts(etree.tostring(child, encoding="unicode", with_tail=False), world).values())]
    drop = _sparing(top, drop, keep)
    if not drop:
        return Trimmed(tree)
    closing = children[-1].tail
    dropped = []
    for child in drop:
        dropped.append(etree.tostring(child, encoding="unicode", with_tail=False).split(">", 1)[0] + ">")
        top.remove(child)
    kept = [child for child in top if isinstance(child.tag, str)]
    kept[-1].tail = closing
    return Trimmed(etree.tostring(root, encoding="unicode"), dropped)


def _sparing(top, drop: list, keep: Sequence[str]) -> list:
    """``drop`` less the children whose removal would leave ``top`` without an element of ``keep``
    that it has now (looked at in order, each after the ones before it are gone)."""
    if not keep:
        return drop

    def names(elements) -> set:
        return {element.tag for child in elements for element in child.iter() if isinstance(element.tag, str)}

    children = [child for child in top if isinstance(child.tag, str)]
    wanted = set(keep) & names(children)
    gone: list = []
    for child in drop:
        rest = [c for c in children if c is not child and all(c is not g for g in gone)]
        if wanted <= names(rest):
            gone.append(child)
    return gone
