"""Which object goes on which, as the description says it.

The small model reads "build a tower: the large red cube at the bottom, the medium green cube on
it and the small yellow cube on top" and writes ``Pick red_large`` then ``Stack red_large on
green_medium``: the right cubes, stacked upside down. The zero-shot adapter did it on every
tower of the benchmark, and so did the one-shot adapter, which had seen that very phrasing
about fifty times in training. A grammar that offers ``Stack``'s ``object`` and ``on`` ports
each every named cube cannot stop it; one that offers only the stated (upper, lower) pairs can.

The reader works on the description alone, like the rest of the grounding
(:mod:`toolkit.generators.coverage` for places and objects, :mod:`toolkit.generators.quantities`
for numbers). It finds the cubes a sentence names (the same mentions the grounding counts) and
reads two kinds of statement:

* a pair: "put A on top of B", "A onto B", "stack A on B", "A belongs on top of B", and "grasp A,
  then put it on top of B" (an "it" that a verb of putting takes is the cube named last);
* layers: "A at the bottom, B in the middle and C on top", "A as its base and B above it",
  "a tower on A: B, then C on top, in that order" (each cube on the one before it, bottom up).

A pair said with a verb of state ("A sits on B", "A is sitting on top of B", "piled on", and
the same verb carried on by ellipsis: "A sits on B and C on D") is how the table is now, not
what to do, and is kept apart (:attr:`StackReading.facts`). A pair under "don't", "never" or
"not" is neither.

:func:`grounded_stacks` turns a reading into the grammar's terms: ``Stack`` may write only the
stated pairs (the two ports together, :func:`toolkit.model.grammar.compile_ebnf`'s
``together``), and, when the description names nowhere to put anything (no bin, zone or spot),
``Pick`` is not offered a cube that only ever holds another one up: the bottom of a tower that
stays where it is. A cube said to be sitting on another one may still be picked (it may have to
be cleared first).
"""

from __future__ import annotations

import copy
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

#: the stacking action and its ports: the cube put down, and the cube it goes on
STACK, UPPER, LOWER = "Stack", "object", "on"
#: the action that lifts a cube, and its port that names the cube
PICK, PICKED = "Pick", "object"

# the grounding's own word list, so that a word index here is one in coverage.mention_positions
from .coverage import _WORD as _TOKEN  # noqa: E402
_SENTENCE_END = {".", ";", "!", "?"}
#: nouns that end a cube's mention ("the small red cube", "the large blue one")
_NOUNS = {"cube", "cubes", "block", "blocks", "one", "box"}
#: verbs of state: a pair said with one describes the table as it is
_FACT = {"sits", "sit", "sitting", "is", "are", "lies", "lie", "lying", "rests", "rest", "resting",
         "piled", "stands", "standing", "was", "were", "already"}
#: verbs of doing: a pair said with one is a step to take
_GOAL = {"put", "place", "stack", "set", "move", "goes", "go", "belongs", "belong", "build", "make",
         "lay", "drop", "pile"}
#: verbs whose "it" is the cube they put somewhere ("then stack it on B")
_PUTTING = {"put", "set", "stack", "place", "drop", "lay", "move", "pile"}
_NEGATION = {"don", "dont", "not", "never", "t"}
#: the words between two cubes that say the first goes on the second (articles dropped)
_PAIR_GAPS = {("on",), ("onto",), ("on", "to"), ("atop",), ("on", "top", "of"), ("upon",),
              ("down", "on", "top", "of")}
#: a cube's role in a layered statement: (words after it, rank from the bottom)
_ROLES = ((("at", "bottom"), 0), (("as", "base"), 0), (("as", "its", "base"), 0), (("as", "the", "base"), 0),
          (("on", "bottom"), 0), (("in", "middle"), 1), (("on", "it"), 1), (("above", "it"), 1),
          (("on", "top", "of", "it"), 1), (("on", "top"), 2), (("at", "top"), 2))
#: words that make a sentence a tower said in layers, even without a role for its first cube
_LAYER_CUES = (("tower", "on"), ("stack", "on"), ("bottom", "to", "top"), ("in", "that", "order"))


@dataclass
class StackReading:
    """What a description says about cubes on cubes: ``goals`` to build and ``facts`` as found,
    each an ordered list of (upper, lower) pairs."""

    goals: list[tuple[str, str]] = field(default_factory=list)
    facts: list[tuple[str, str]] = field(default_factory=list)

    def unmoved(self) -> set[str]:
        """Cubes that hold another one up in a goal and are never said to be lifted, moved off
        anything or to sit on anything: the base of a tower that stays where it is."""
        lifted = {upper for upper, _ in self.goals} | {upper for upper, _ in self.facts}
        return {lower for _, lower in self.goals} - lifted


@dataclass
class _Mention:
    value: str
    start: int   # index of its first word
    end: int     # index after its last word


def _mentions(description: str, objects: Sequence[str], words: list[str]) -> list[_Mention]:
    """Where ``description`` names each of ``objects``, first to last; overlapping mentions keep
    the longest (the same word cannot name two cubes)."""
    from .coverage import mention_positions

    found = []
    for value in objects:
        parts = {p for p in value.casefold().split("_") if p}
        for start in mention_positions(description, value):
            end = start
            while end < len(words) and end - start < len(parts) + 2 and (words[end] in parts or words[end] in _NOUNS):
                end += 1
            if end > start:
                found.append(_Mention(value, start, end))
    found.sort(key=lambda m: (m.start, -(m.end - m.start)))
    kept: list[_Mention] = []
    for mention in found:
        if kept and mention.start < kept[-1].end:
            continue
        kept.append(mention)
    # "grasp A, then put it on top of B": an "it" that a verb of putting takes is the cube named last
    named = list(kept)
    for i, word in enumerate(words):
        if word == "it" and i and words[i - 1] in _PUTTING:
            before = [m for m in named if m.end <= i]
            if before:
                kept.append(_Mention(before[-1].value, i, i + 1))
    kept.sort(key=lambda m: m.start)
    return kept


def _without_articles(words: Sequence[str]) -> tuple[str, ...]:
    return tuple(w for w in words if w not in ("the", "a", "an"))


def _sentences(words: list[str]) -> list[tuple[int, int]]:
    spans, start = [], 0
    for i, word in enumerate(words):
        if word in _SENTENCE_END:
            spans.append((start, i))
            start = i + 1
    spans.append((start, len(words)))
    return [(a, b) for a, b in spans if b > a]


def _mood(words: list[str], sentence_start: int, upto: int) -> str:
    """``fact``, ``goal`` or ``negated``: the nearest verb before word ``upto`` in its sentence."""
    for i in range(upto - 1, sentence_start - 1, -1):
        word = words[i]
        if word in _NEGATION:
            return "negated"
        if word in _FACT | _GOAL:
            if set(words[max(sentence_start, i - 3):i]) & _NEGATION:
                return "negated"   # "don't put", "never stack", "is not on"
            return "fact" if word in _FACT else "goal"
    return "goal"


def _role(words: list[str], mention: _Mention, limit: int) -> int | None:
    """The layer a cube's mention gives it ("at the bottom" 0, "in the middle" 1, "on top" 2),
    read from the words after it up to ``limit`` (the next cube or a comma)."""
    after = _without_articles(words[mention.end:limit])
    for i in range(len(after)):
        for phrase, rank in _ROLES:
            end = i + len(phrase)
            # "on top" is the top layer, "on top of" the start of a pair
            if after[i:end] == phrase and not (rank == 2 and after[end:end + 1] == ("of",)):
                return rank
    return None


def read_stacks(description: str, objects: Sequence[str]) -> StackReading:
    """The stacking the description states among ``objects`` (the world's cube names)."""
    words = _TOKEN.findall(description.casefold())
    mentions = _mentions(description, objects, words)
    reading = StackReading()
    for start, stop in _sentences(words):
        inside = [m for m in mentions if start <= m.start < stop]
        if len(inside) < 2:
            continue
        layered = _layers(words, inside, start, stop)
        if layered:
            for pair in layered:
                if pair not in reading.goals:
                    reading.goals.append(pair)
            continue
        for upper, lower in zip(inside, inside[1:]):
            gap = _without_articles(words[upper.end:lower.start])
            # "A goes on B", "A belongs on top of B", "A is sitting on B": leading verbs say the mood
            verbs = 0
            while verbs < min(2, len(gap)) and gap[verbs] in _FACT | _GOAL:
                verbs += 1
            if gap[verbs:] not in _PAIR_GAPS or upper.value == lower.value:
                continue
            mood = _mood(words, start, upper.start)
            if verbs:
                mood = "fact" if any(w in _FACT for w in gap[:verbs]) else "goal"
            target = {"goal": reading.goals, "fact": reading.facts}.get(mood)
            if target is not None and (upper.value, lower.value) not in target:
                target.append((upper.value, lower.value))
    return reading


def _layers(words: list[str], inside: list[_Mention], start: int, stop: int) -> list[tuple[str, str]]:
    """A sentence's tower said in layers as (upper, lower) pairs, bottom up; [] when it is not one."""
    ranks = []
    for i, mention in enumerate(inside):
        limit = inside[i + 1].start if i + 1 < len(inside) else stop
        comma = next((j for j in range(mention.end, limit) if words[j] == ","), limit)
        ranks.append(_role(words, mention, comma))
    text = _without_articles(words[start:stop])
    cued = any(text[i:i + len(cue)] == cue for cue in _LAYER_CUES for i in range(len(text)))
    if 0 not in ranks and not cued:
        return []
    if _mood(words, start, inside[0].start) != "goal":
        return []
    order = list(range(len(inside)))
    if 0 in ranks:
        # the bottom first, then the rest as said, explicit middles before explicit tops
        base = ranks.index(0)
        rest = [i for i in order if i != base]
        rest.sort(key=lambda i: (ranks[i] if ranks[i] is not None else 1, i))
        order = [base] + rest
    else:
        # "a tower on A: B, then C", "stack A, B and C, bottom to top": as said
        before = [i for i in order
                  if _without_articles(words[max(start, inside[i].start - 3):inside[i].start])[-1:] == ("on",)]
        if before:
            order = before[:1] + [i for i in order if i != before[0]]
    cubes = [inside[i].value for i in order]
    if len(set(cubes)) != len(cubes):
        return []
    return [(upper, lower) for lower, upper in zip(cubes, cubes[1:])]


def _port(action, name: str):
    return next((p for p in getattr(action, "ports", ()) or () if p.name == name), None)


def grounded_stacks(description: str, actions: Sequence) -> tuple[list, dict]:
    """``(actions, together)`` for the grammar: ``together`` maps ``Stack`` to the stated goal
    pairs as ``{"object": upper, "on": lower}`` port values, when the description states any
    among the cubes its ports offer, and the copies of ``actions`` offer ``Stack``'s ports only
    the cubes of those pairs; when it names no place to put anything, their ``Pick`` is not
    offered the unmoved cubes either (:meth:`StackReading.unmoved`). Nothing changes when no
    pair is stated, or no stated pair is among the offered values."""
    stack = next((a for a in actions if a.name == STACK), None)
    upper_port, lower_port = (_port(stack, UPPER), _port(stack, LOWER)) if stack else (None, None)
    if upper_port is None or lower_port is None or not upper_port.values or not lower_port.values:
        return list(actions), {}
    objects = sorted(set(upper_port.values) | set(lower_port.values))
    reading = read_stacks(description, objects)
    pairs = [(u, l) for u, l in reading.goals if u in upper_port.values and l in lower_port.values]
    if not pairs:
        return list(actions), {}
    together = {stack.name: [{upper_port.name: u, lower_port.name: l} for u, l in pairs]}
    unmoved = reading.unmoved()
    if _names_a_place(description, actions, set(objects)):
        unmoved = set()
    grounded = []
    for action in actions:
        action = copy.deepcopy(action)
        if action.name == stack.name:
            # each port on its own offers what the pairs offer it, so that the decoder's guards
            # (which read single ports) know that the base is never put on anything
            for port, values in ((_port(action, upper_port.name), {u for u, _ in pairs}),
                                 (_port(action, lower_port.name), {l for _, l in pairs})):
                port.values = [v for v in port.values if v in values]
        port = _port(action, PICKED) if action.name == PICK else None
        if port is not None and port.values and unmoved:
            kept = [v for v in port.values if v not in unmoved]
            if kept:
                port.values = kept
        grounded.append(action)
    return grounded, together


def _names_a_place(description: str, actions: Sequence, objects: set[str]) -> bool:
    """Whether the description names a place (bin, zone, spot) that some port offers, other than a cube."""
    from .coverage import says

    places = {v for action in actions for port in getattr(action, "ports", ()) or ()
              if getattr(port, "type", None) == "place" for v in port.values or ()} - objects
    return any(says(description, place) for place in places)
