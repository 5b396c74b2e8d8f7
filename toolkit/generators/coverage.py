"""Which of the world's names a task description says, and how many of them a tree uses.

A small model's commonest mistake on the benchmark is a tree that stops short: of the 41
trees the stage-2 adapter got wrong zero-shot, 26 leave out a value the operator named
("drive from shelf A to the packing station" answered with ``MoveTo shelf_a`` alone),
and none of the 11 it got right does. So when ``btgenbot2`` samples several candidates
(``rerank``), how many of the named values a tree uses, and in which order
(:func:`order_agreement`), rank them (:mod:`toolkit.generators.rerank`). Only the prompt is
read: the description and the values its action list offers, never the task's goal. The same
rules ground the grammar (``ground``, on by default):
:func:`grounded_actions` offers a port only the named values, which keeps the model from
places and objects nobody mentioned (21.15% -> 26.92% zero-shot with the stage-3 adapter).

A value counts as named when one of its surface forms (:func:`toolkit.synth.words.value_forms`,
"the packing station", "room 101") appears, or when all the words of its name appear close
together in any order ("the red bin" for ``bin_red``, "the hallway's east end" does not:
``hall`` is not ``hallway``), a letter or number right after the word before it ("shelf A").
The head of a form "the west end of the hall" said on its own ("patrol the hallway: go out to
its west end") names the value when the description names the hall, or a word that starts with
it, somewhere.
A place said only after "from", "off" or "out of" (in the same clause: "starting from packing,
inspect shelf C" names shelf C) is where the robot starts, not named. A tree
uses a value when a port or a loop queue carries it, or when a node's name contains it
(``GoToDock`` uses ``dock``).
"""

from __future__ import annotations

import re
from typing import Iterable, Sequence

_WORD = re.compile(r"[a-z0-9]+|[,.;:!?]")
_ARTICLES = ("the ", "a ", "an ")


def _words(text: str) -> list[str]:
    """Lower-case words, and ``|`` where a clause ends (a comma, a full stop): "from" reaches no further."""
    return [w if w[0].isalnum() else "|" for w in _WORD.findall(text.casefold())]


def _without_article(phrase: str) -> str:
    """``phrase`` without a leading "the", "a" or "an"."""
    for article in _ARTICLES:
        if phrase.startswith(article):
            return phrase[len(article):]
    return phrase


def offered_values(actions: Sequence) -> list[str]:
    """The world's names that the action list's world-bound ports take, in order, once each (an
    enum's members are words like "red" or "any" that a description uses for other things)."""
    from ..synth.words import WORLD_BOUND

    seen: dict[str, None] = {}
    for action in actions:
        for port in getattr(action, "ports", ()) or ():
            if getattr(port, "type", None) in WORLD_BOUND:
                for value in getattr(port, "values", ()) or ():
                    seen.setdefault(str(value), None)
    return list(seen)


#: words after which a place is where the robot starts, not where it should go
_START = re.compile(r"\b(from|off|out of)\s+(\w+\s+){0,2}$")


def mention_positions(description: str, value: str) -> list[int]:
    """Word indexes (in :func:`_words`'s list) where ``description`` names ``value``, first to
    last; a mention after "from" in the same clause (the start) does not count."""
    from ..synth.words import value_forms

    text = " ".join(_words(description))
    words = text.split()
    starts = []   # word indexes where a mention begins
    for form in value_forms(value):
        form = _without_article(" ".join(_words(form)))
        if form:
            starts += [len(text[:m.start()].split()) for m in re.finditer(rf"\b{re.escape(form)}\b", text)]
            head, _, whole = form.partition(" of ")
            whole = _without_article(whole)
            if whole and len(head.split()) >= 2 and re.search(rf"\b{re.escape(whole)}", text):
                # "patrol the hallway: go out to its west end": the head of "the west end of the hall"
                # said on its own, where the description names the hall (or the hallway) somewhere;
                # "the east end of the hallway" spelled out is the rule above's to decide
                starts += [len(text[:m.start()].split())
                           for m in re.finditer(rf"\b{re.escape(head)}\b(?! of\b)", text)]
    parts = [p for p in value.casefold().split("_") if p]
    if parts and not (len(parts) == 1 and len(parts[0]) < 3):
        # a letter or a number is said right after the word before it: "shelf a", "room 101"
        pairs = {(parts[i - 1], parts[i]) for i in range(1, len(parts)) if len(parts[i]) == 1 or parts[i].isdigit()}
        span = len(parts) + 1
        for i, word in enumerate(words):
            window = words[i:i + span]
            if word in parts and set(parts) <= set(window) and \
                    all(any(window[j:j + 2] == list(pair) for j in range(len(window) - 1)) for pair in pairs):
                starts.append(i)
    return sorted(i for i in set(starts) if not _START.search(" ".join(words[:i]) + " "))


def says(description: str, value: str) -> bool:
    """Whether ``description`` names ``value`` (see the module's rules)."""
    return bool(mention_positions(description, value))


def named_values(description: str, actions: Sequence) -> list[str]:
    """The offered values that ``description`` names."""
    return [v for v in offered_values(actions) if says(description, v)]


def grounded_actions(description: str, actions: Sequence) -> list:
    """Copies of ``actions`` whose world-bound ports offer only the values ``description`` names,
    for a port that takes at least one of them; other ports keep all their values. A grammar
    compiled from them (``btgenbot2``'s ``ground`` option) cannot write a place or an object the
    operator never mentioned. A named door also grounds the places on either side of it (those
    whose name is the door's and a side, ``door_a_west`` for ``door_a``): going "through door A"
    means passing them, and the worlds name them so."""
    import copy

    from ..synth.words import WORLD_BOUND

    named = set(named_values(description, actions))
    doors = {v for action in actions for port in getattr(action, "ports", ()) or ()
             if getattr(port, "type", None) == "door" for v in port.values or () if v in named}
    named |= {v for v in offered_values(actions) if any(v.startswith(door + "_") for door in doors)}
    grounded = []
    for action in actions:
        action = copy.deepcopy(action)
        for port in getattr(action, "ports", ()) or ():
            if getattr(port, "type", None) in WORLD_BOUND and getattr(port, "direction", "input") != "output":
                kept = [v for v in port.values or () if v in named]
                if kept:
                    port.values = kept
        grounded.append(action)
    return grounded


def used_values(tree: str, values: Iterable[str]) -> set[str]:
    """Those of ``values`` the tree text uses: as an attribute value, a loop queue item, or in a node's name."""
    return set(used_in_order(tree, values))


def named_in_order(description: str, named: Sequence[str]) -> list[str]:
    """``named`` in the order the description first names them (values it never names are left out)."""
    first = {value: mention_positions(description, value) for value in named}
    return sorted((v for v in named if first[v]), key=lambda v: first[v][0])


#: an element's start tag: its name, then its attributes (a quoted value may hold ">"; the text may end mid-tag)
_TAG = re.compile(r'<\s*([A-Za-z_][\w.]*)((?:[^>"]|"[^"]*(?:"|$))*)(?:>|$)')


def _element_uses(tree: str, values: Sequence[str]):
    """For each element of the tree text, first to last, the ``values`` it uses: as an attribute
    value, a loop queue item (``a;b``), or in its node's name (``GoToDock`` uses ``dock``)."""
    for tag in _TAG.finditer(tree):
        name = tag.group(1).casefold()
        attributes = re.findall(r'=\s*"([^"]*)"', tag.group(2))
        items = set(attributes) | {item for value in attributes for item in value.split(";") if item}
        yield [value for value in values
               if value in items or (len(value) > 2 and value.casefold().replace("_", "") in name)]


def used_in_order(tree: str, values: Iterable[str]) -> list[str]:
    """Those of ``values`` the tree uses, in the order the document first uses them (a use as
    :func:`_element_uses` finds one)."""
    order: dict[str, None] = {}
    for used in _element_uses(tree, list(values)):
        for value in used:
            order.setdefault(value, None)
    return list(order)


def order_agreement(tree: str, description: str, named: Sequence[str]) -> int:
    """How many named values the tree uses in the order the description names them: the longest
    common subsequence of the two orders. "Reception, then the open-plan area, then back to the
    dock" answered by a tree that docks first scores 2, not 3."""
    said, used = named_in_order(description, named), used_in_order(tree, named)
    lengths = [[0] * (len(used) + 1) for _ in range(len(said) + 1)]
    for i, a in enumerate(said):
        for j, b in enumerate(used):
            lengths[i + 1][j + 1] = lengths[i][j] + 1 if a == b else max(lengths[i][j + 1], lengths[i + 1][j])
    return lengths[-1][-1]


def use_counts(tree: str, values: Iterable[str]) -> dict[str, int]:
    """How many elements of the tree text use each of ``values`` (an element that uses a value in
    two ports counts once)."""
    values = list(values)
    counts = dict.fromkeys(values, 0)
    for used in _element_uses(tree, values):
        for value in used:
            counts[value] += 1
    return counts


def coverage(tree: str, named: Sequence[str]) -> int:
    """How many of the ``named`` values the tree uses."""
    return len(used_values(tree, named))
