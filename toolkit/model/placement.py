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

A leaf that is another node's set-up step (the palette's ``after``: ``Pick`` before ``Place``,
``GoToDock`` before ``Charge``) has only the places before the first element of a node that comes
after it (:func:`before_dependents`): the model scored the ``Pick`` that one-shot
``manip-medium-07`` left out best after the fallback that places the cube, where it cannot help.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..generators.attempts import ATTEMPTS_PORT, RETRY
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


def retry_points(text: str, targets) -> list[Insertion]:
    """The places in ``text`` (a finished answer) where a ``RetryUntilSuccessful`` could open
    around a leaf: before each self-closing element of one of ``targets`` (leaf name -> its stated
    count, :func:`~toolkit.generators.attempts.retry_targets`) inside the main tree's top node, at
    its indentation, with that count, the leaf's own tag going on one level deeper. What follows
    the tag's name (the leaf's ports, the closing of the retry) is left to the model."""
    points: list[Insertion] = []
    for match in _NEXT_LINE.finditer(text):
        line_break, opener, name = match.groups()
        cut = match.start() + 1
        if opener != "<" or name not in targets or not _inside_top(text[:cut]):
            continue
        end = text.find(">", match.end())
        if end < 0 or text[end - 1] != "/":
            continue  # a leaf written as a pair, or cut off
        indent = line_break[1:]
        points.append(Insertion(cut, f'\n{indent}<{RETRY} {ATTEMPTS_PORT}="{targets[name]}">\n{indent}  <{name}'))
    return points


def ranked_points(decoder, prompt_ids: list[int], row: list[int], points_of) -> list[tuple[float, Insertion]]:
    """The places ``points_of(text)`` finds in the answer ``row`` (token ids; ``text`` is its
    decoded text), those at a token boundary, with the model's score for going on there with each
    one's continuation (:meth:`~toolkit.model.decode.Decoder.continuation_scores`), best first."""
    tokenizer = decoder.tokenizer
    text = tokenizer.decode(row, skip_special_tokens=True)
    boundaries = token_boundaries(tokenizer, row)
    points = [p for p in points_of(text) if p.cut in boundaries]
    if not points:
        return []
    cuts = [(boundaries[p.cut], tokenizer(p.continuation, add_special_tokens=False)["input_ids"]) for p in points]
    scores = decoder.continuation_scores(prompt_ids, row, cuts)
    return sorted(zip(scores, points), key=lambda item: (-item[0], item[1].cut))


def _ends_with_leaf(text: str, name: str) -> bool:
    """Does ``text`` end with a self-closing ``name`` leaf (``<Pick object="red_small"/>``)?"""
    return re.search(r"<" + re.escape(name) + r"(?:\s[^>]*)?/>$", text) is not None


def stack_points(text: str, upper: str, lower: str) -> list[Insertion]:
    """The places in ``text`` (a finished answer) where a stated stacking that it leaves out,
    ``upper`` on ``lower``, could go as a set-up and a stack (``<Pick object=upper/>`` and ``<Stack
    object=upper on=lower/>``, the names of :mod:`toolkit.generators.stacks`): before each element
    or closing tag of a sequence inside the main tree's top node (a step, not another
    alternative), not right after a Pick (the hand would be full), after the stack that puts
    ``lower`` on something and before the first stack on ``upper`` (a tower is built bottom up)."""
    from ..generators.stacks import LOWER, PICK, PICKED, STACK, UPPER
    from .repeats import SEQUENCES

    built = re.search(f'<{STACK}\\s[^>]*{UPPER}="{re.escape(lower)}"[^>]*/>', text)
    above = re.search(f'<{STACK}\\s[^>]*{LOWER}="{re.escape(upper)}"', text)
    points = []
    for point in insertion_points(text, PICK):
        if point.at_end or (built and point.cut < built.end()) or (above and point.cut > above.start()):
            continue
        stack_open = open_elements(text[:point.cut])
        if not stack_open or stack_open[-1][0] not in SEQUENCES or _ends_with_leaf(text[:point.cut], PICK):
            continue  # another alternative, or the hand is full
        indent = point.continuation[1:len(point.continuation) - len("<" + PICK)]
        points.append(Insertion(point.cut, f'\n{indent}<{PICK} {PICKED}="{upper}"/>'
                                           f'\n{indent}<{STACK} {UPPER}="{upper}" {LOWER}="{lower}"/>'))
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


def setup_steps(actions, palette=None) -> dict[str, dict]:
    """``name -> set-up step -> the ports they share`` (the palette's ``after``) for the offered
    actions that have any: from ``palette`` when given, else from the first shipped palette with a
    node of that name and kind."""
    from .grammar import node_model_for

    found = {}
    for action in actions:
        model = node_model_for(action, palette)
        if model is not None and model.after:
            found[action.name] = dict(model.after)
    return found


def before_dependents(points: list[Insertion], text: str, name: str, after: dict) -> list[Insertion]:
    """Those of ``points`` no later than the first element in ``text`` of a node that comes after
    ``name`` (``after`` as from :func:`setup_steps`): a set-up step goes before what needs it."""
    dependents = sorted(step for step, setups in after.items() if name in setups)
    if not dependents:
        return points
    first = re.search(r"<(?:" + "|".join(map(re.escape, dependents)) + r")[\s/>]", text)
    return points if first is None else [point for point in points if point.cut <= first.start()]


def ranked_insertions(decoder, prompt_ids: list[int], row: list[int], redirected: int,
                      after: dict | None = None, policy=None) -> list[tuple[float, Insertion]]:
    """The :func:`insertion_points` of the leaf the cover guard wrote at token ``redirected`` of
    ``row`` (only those :func:`before_dependents` keeps, with ``after``, and, with ``policy``, a
    :class:`~toolkit.model.repeats.RepeatPolicy`, those it :meth:`fits` after), with their scores
    (:meth:`~toolkit.model.decode.Decoder.continuation_scores`), best first; empty when that leaf
    or a place for it cannot be read, or when the end is the only place."""
    tokenizer = decoder.tokenizer
    name = placed_name(tokenizer.decode(row[redirected:], skip_special_tokens=True))
    if name is None:
        return []
    text = tokenizer.decode(row[:redirected], skip_special_tokens=True)
    boundaries = token_boundaries(tokenizer, row[:redirected])
    every = [p for p in insertion_points(text, name) if p.cut in boundaries]
    points = before_dependents(every, text, name, after or {})
    if policy is not None:
        points = [p for p in points if p.at_end or policy.fits(text[:p.cut], name)]
    if not points or not any(p.at_end for p in every) or (len(points) < 2 and points[0].at_end):
        return []
    cuts = [(boundaries[p.cut], tokenizer(p.continuation, add_special_tokens=False)["input_ids"]) for p in points]
    scores = decoder.continuation_scores(prompt_ids, row, cuts)
    return sorted(zip(scores, points), key=lambda item: (-item[0], item[1].cut))


@dataclass
class _Child:
    """One child of the top sequence in an answer's text: where its line and its tag start, where
    it ends, and every element in it (name, attributes, offset)."""

    line_start: int
    start: int
    end: int
    elements: list


def _top_children(text: str) -> list[_Child] | None:
    """The top sequence's children in ``text`` (a finished answer); None when the top is not a sequence."""
    from .repeats import SEQUENCES
    from .textscan import ANY_TAG, ATTRIBUTE

    children: list[_Child] = []
    depth = 0
    top = None
    for tag in ANY_TAG.finditer(text):
        closing, name, attributes, empty = tag.groups()
        if closing:
            depth -= 1
            if depth == 3 and children:
                children[-1].end = tag.end()
            continue
        if depth == 2 and top is None:
            top = name
        elif depth >= 3:
            if top not in SEQUENCES:
                return None
            if depth == 3:
                line_start = text.rfind("\n", 0, tag.start()) + 1
                children.append(_Child(line_start, tag.start(), tag.end(), []))
            children[-1].elements.append((name, dict(ATTRIBUTE.findall(attributes)), tag.start()))
        if not empty:
            depth += 1
    return children if top in SEQUENCES else None


def misplaced_setup(text: str, after: dict) -> tuple[int, str] | None:
    """A set-up step the top sequence has after what needs it: ``(cut, leaf)`` for the first child
    of the top sequence that is a lone set-up leaf (``after`` as in a palette: node -> set-up node
    -> shared ports) of an element in an earlier child with the same shared values, when no such
    set-up element comes before that element. Only a set-up leaf the pair pins down counts: all its
    ports are shared ones (``Pick`` of the placed object, ``GoToDock``), not ``OpenDoor``'s
    ``MoveTo`` to anywhere. ``text[:cut]`` ends just before that earlier child's
    line and ``leaf`` is the set-up leaf's own text: decoded again from there, the answer does
    the set-up first (one-shot ``manip-medium-07`` wrote its ``Pick`` after the fallback that
    places the cube)."""
    children = _top_children(text) if after else None
    for j, late in enumerate(children or ()):
        name, values, _ = late.elements[0]
        if len(late.elements) != 1:
            continue
        for earlier in children[:j]:
            for dependent, attributes, offset in earlier.elements:
                shared = after.get(dependent, {}).get(name)
                if shared is None or any(attributes.get(p) != values.get(p) for p in shared) \
                        or set(values) - set(shared) - {"name"}:
                    continue  # not its set-up, or one the pair does not pin down (a MoveTo somewhere)
                done = any(other == name and all(a.get(p) == values.get(p) for p in shared)
                           for child in children for other, a, at in child.elements if at < offset)
                if not done:
                    return earlier.line_start, text[late.start:late.end]
    return None
