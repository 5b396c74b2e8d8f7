"""Where a missing step goes: the cover guard's leaf put where the model itself expects it most.

The cover guard (:mod:`toolkit.model.cover`) only acts when the model is about to close the top
sequence, so the leaf it makes the model write lands at the end of the tree. That is right for
"carry it over the bin and just let go" (the ``OpenGripper`` comes last), and wrong for "if box 3
isn't there, come back to the dock": there the model had written
``Fallback[Sequence[IsObjectAt, MoveTo packing], MoveTo packing]`` and the ``GoToDock`` it left out
belongs in place of the second ``MoveTo``, not after the Fallback.

So once a tree was redirected, :func:`insertion_points` lists every place inside the top node
where the missing leaf's tag could open: before each element (as its sibling, the indentation of
that element) and before each closing tag (as the last child, the indentation of the child before
it), and at the end, where the guard put it. The decoder scores the opening of the tag at each
(:meth:`~toolkit.model.decode.Decoder.continuation_scores`: the model's log-probability of the line
break, the indentation and ``<Name``, unconstrained, after the answer up to that point), and the
answer is written again from the best place (``prefix`` of
:meth:`~toolkit.model.decode.Decoder.sample`, the guard still on) unless the best is the end. What
follows the inserted leaf is the model's own again: it may go on with the rest of the old answer,
or leave out what the leaf replaces.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from .cover import FRAME
from .grammar import open_elements

#: a complete tag's ``>``, the line break and indentation after it, and the next tag's start
_NEXT_LINE = re.compile(r">(\n[ ]*)(</?)([A-Za-z_][A-Za-z0-9_]*)")
#: the indentation of the line a position stands on
_LINE_INDENT = re.compile(r"(?:^|\n)([ ]*)[^\n]*$")


@dataclass(frozen=True)
class Insertion:
    """One place for the missing leaf: the answer is cut after character ``cut`` (just after a
    tag's ``>``) and goes on with ``continuation`` (a line break, indentation and ``<Name``)."""

    cut: int
    continuation: str
    at_end: bool = False


def _inside_top(text: str) -> bool:
    """Is the end of ``text`` inside the main tree's top node (not at the frame's level)?"""
    stack = open_elements(text)
    return len(stack) >= 3 and tuple(name for name, _ in stack[:2]) == FRAME


def _indent_of_line_before(text: str, cut: int) -> str:
    """The indentation of the line that the character before ``cut`` stands on."""
    found = _LINE_INDENT.search(text[:cut])
    return found.group(1) if found else ""


def insertion_points(text: str, name: str) -> list[Insertion]:
    """The places in ``text`` (an answer up to where the top sequence would have closed) where the
    leaf ``name`` could open, in order; the last one (``at_end``) is the top sequence's last child,
    where the cover guard puts it."""
    points: list[Insertion] = []
    for match in _NEXT_LINE.finditer(text):
        cut = match.start() + 1
        if not _inside_top(text[:cut]):
            continue
        line_break, opener, _ = match.groups()
        # before an element: its sibling, at its indentation; before a closing tag: the last child,
        # at the indentation of the child before it
        indent = line_break[1:] if opener == "<" else _indent_of_line_before(text, cut)
        points.append(Insertion(cut, "\n" + indent + "<" + name))
    end = len(text.rstrip(" \n"))
    if end and text[end - 1] == ">" and _inside_top(text[:end]):
        points.append(Insertion(end, "\n" + _indent_of_line_before(text, end) + "<" + name, at_end=True))
    return points


def token_boundaries(tokenizer, row: list[int]) -> dict[int, int]:
    """``{character offset: token count}`` for every token boundary of ``row``'s decoded text."""
    offsets = {0: 0}
    for n in range(1, len(row) + 1):
        offsets.setdefault(len(tokenizer.decode(row[:n], skip_special_tokens=True)), n)
    return offsets


def placed_name(text_after: str) -> str | None:
    """The name of the tag the cover guard opened at the start of ``text_after``."""
    found = re.match(r"\s*<([A-Za-z_][A-Za-z0-9_]*)", text_after)
    return found.group(1) if found else None


def ranked_insertions(decoder, prompt_ids: list[int], row: list[int], redirected: int) -> list[tuple[float, Insertion]]:
    """The :func:`insertion_points` of the leaf the cover guard wrote at token ``redirected`` of
    ``row``, with their scores (:meth:`~toolkit.model.decode.Decoder.continuation_scores`), best
    first; empty when that leaf or a place for it cannot be read."""
    tokenizer = decoder.tokenizer
    name = placed_name(tokenizer.decode(row[redirected:], skip_special_tokens=True))
    if name is None:
        return []
    text = tokenizer.decode(row[:redirected], skip_special_tokens=True)
    boundaries = token_boundaries(tokenizer, row[:redirected])
    points = [p for p in insertion_points(text, name) if p.cut in boundaries]
    if not any(p.at_end for p in points) or len(points) < 2:
        return []
    cuts = [(boundaries[p.cut], tokenizer(p.continuation, add_special_tokens=False)["input_ids"]) for p in points]
    scores = decoder.continuation_scores(prompt_ids, row, cuts)
    return sorted(zip(scores, points), key=lambda item: (-item[0], item[1].cut))
