"""Where a way round goes: the part of an answer that tries a step the description says may fail,
opened as the first child of a new ``Fallback`` whose next child is the way round.

:func:`toolkit.generators.detours.detour_targets` reads which steps those are. A step has a way
round when it, or an element around it, is a child of a ``Fallback`` (or ``RoundRobin``) before
its last child, the first child of a ``RecoveryNode`` or of an ``IfThenElse`` with an else branch,
or the child of a ``ForceSuccess`` (:func:`toolkit.alternatives.without_way_round`,
:func:`lacks_way_round`): then its failure is not the end of the tree. One element of the
step with a way round is enough, since the way round's own drive has none and needs none. A
Fallback around the door check alone (``Fallback[IsDoorOpen, OpenDoor]``) is no way round: there
the door is the last child.

For an answer without one, :func:`detour_prefix` takes the part that tries the step: the element
around it that is a step of a sequence (the door check), with the steps before and after it that are
leaves of the step's set-up (the palette's ``after``: ``OpenDoor`` after a ``MoveTo``), the drive up
to the door and the drive through it. A step with no set-up, such as a drive, is a part on its own.
A part that is all of its sequence is that sequence. The prefix is the answer up to the part, then a
``<Fallback>`` (around a ``<Sequence>`` for a part of several steps), the part indented to match,
and the Fallback's next child, the part's drive through, when it has one; else the model writes it
from the line break on, as it writes every element, and the grammar gives a Fallback a second child.
All 96 training trees with a stated way round end it where the part ends (47 with that drive alone,
49 by way of another place first), and the benchmark's "go round by the north passage" names no
place to drive to: the planner finds the long way. Where the part is a Fallback's last child
already, the way round goes after it, as that Fallback's next child; where it is the door check
alone, as the door check's next child. Either way no new level of nesting is opened, which the
grammar's depth limit may refuse.

Decoded from there (:meth:`~toolkit.model.decode.Decoder.sample`'s ``prefix``), the model closes
the way round or goes on with it, and then goes on as the old answer drafts it. A way round by way
of a named place is left to a further child of the model's, if it writes one. The answer's text is
read as the model writes it, one element per line (else no prefix is made), and SubTrees are not
followed: the embedded model writes one tree.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..alternatives import FALLBACKS, without_way_round
from ..handover import SEQUENCES
from .textscan import ANY_TAG

_STEP = "  "


@dataclass(eq=False)
class Element:
    """One element of an answer's text: its name, where its line, its tag and its end are."""

    name: str
    line_start: int
    start: int
    end: int = -1
    parent: Element | None = None
    children: list[Element] = field(default_factory=list)


def elements(text: str) -> list[Element]:
    """Every element of ``text`` (a finished answer) in document order, with its parent and children."""
    found: list[Element] = []
    open_: list[Element] = []
    for tag in ANY_TAG.finditer(text):
        closing, name, _, empty = tag.groups()
        if closing:
            if open_ and open_[-1].name == name:
                open_.pop().end = tag.end()
            continue
        parent = open_[-1] if open_ else None
        element = Element(name, text.rfind("\n", 0, tag.start()) + 1, tag.start(), parent=parent)
        if parent is not None:
            parent.children.append(element)
        found.append(element)
        if empty:
            element.end = tag.end()
        else:
            open_.append(element)
    return found


def lacks_way_round(text: str, names) -> Element | None:
    """The first element of ``text`` named one of ``names`` of which no element has a way round
    (:func:`toolkit.alternatives.without_way_round`; the way round's own drive has none, and needs
    none), or None."""
    found = elements(text)
    lacking = without_way_round(found[:1], lambda e: e.name, lambda e: e.children, list(names))
    return lacking[0] if lacking else None


def _indented(text: str, start: int, end: int, by: str) -> str:
    """The lines of ``text[start:end]`` (``start`` at a line start), each indented by ``by`` more."""
    return "\n".join(by + line if line.strip() else line for line in text[start:end].split("\n"))


def detour_prefix(text: str, names, after: dict | None = None) -> str | None:
    """The prefix that opens a way round for the first element of ``text`` named one of ``names``
    that lacks one (see the module); ``after`` is the palette's set-up steps (as from
    :func:`~toolkit.model.placement.setup_steps`). None when every such element has a way round,
    or when no sequence holds it."""
    step = lacks_way_round(text, names)
    if step is None:
        return None
    part = step
    while part.parent is not None and part.parent.name not in SEQUENCES:
        part = part.parent
    sequence = part.parent
    if sequence is None or sequence.parent is None:
        return None
    siblings = sequence.children
    at = siblings.index(part)
    first, last = at, at
    if at > 0 and siblings[at - 1].name in (after or {}).get(step.name, {}) and not siblings[at - 1].children:
        first = at - 1
    if at + 1 < len(siblings) and siblings[at + 1].name in (after or {}).get(step.name, {}) \
            and not siblings[at + 1].children:
        last = at + 1
    if first == 0 and last == len(siblings) - 1:
        first_element = last_element = sequence
    else:
        first_element, last_element = siblings[first], siblings[last]
    # the way round goes where the part went: its drive through, when it ends with one
    drive = text[siblings[last].start:siblings[last].end] if last > at else ""
    indent = text[first_element.line_start:first_element.start]
    if indent.strip():
        return None   # not one element per line: nothing to indent to
    # where the Fallback has its two children already, the next line's indentation is written too:
    # left at the last child's end, the model closes the Fallback
    if first_element is last_element and first_element.parent.name in FALLBACKS:
        # the part is a Fallback's last child already: the way round goes after it
        return text[:first_element.end] + "\n" + indent + drive
    if first_element is last_element and first_element.name in FALLBACKS:
        # the part is a Fallback (the door check alone, with no drive through): the way round is its next child
        door = first_element.children[-1]
        return text[:door.end] + "\n" + text[door.line_start:door.start]
    head = text[:first_element.line_start] + indent + "<Fallback>\n"
    if first_element is last_element:
        head += _indented(text, first_element.line_start, last_element.end, _STEP)
    else:
        head += (indent + _STEP + "<Sequence>\n"
                 + _indented(text, first_element.line_start, last_element.end, _STEP * 2) + "\n"
                 + indent + _STEP + "</Sequence>")
    # without a drive through, the model writes the line break and the way round as it writes every
    # element (the grammar gives the new Fallback a second child)
    return head + ("\n" + indent + _STEP + drive if drive else "")
