"""Alternatives that begin the same way: a Fallback's later child, or an IfThenElse's else branch,
whose first leaf is the first leaf of the alternative before it.

A Fallback tries its next child when the one before has failed, and an IfThenElse runs its else
branch instead of its then branch. A second alternative that starts with the very step the
first started with (the same leaf, the same ports) only says that step again:
``<Fallback><Sequence><MoveTo location="room_101"/><MoveTo location="meeting"/></Sequence>
<Sequence><MoveTo location="room_101"/>...`` drives to room 101 once more when the first trip
there has just failed, and an else branch that begins like its then branch makes the condition
moot for that step. Of the 7,784 records of the committed training split 8 do that (5 under a
Fallback, 3 under an IfThenElse), and no reference tree of the benchmark; of the embedded model's
104 zero-shot and one-shot trees on the 52 tasks in session 25, 5 did, all in tasks they failed
(zero-shot ``nav-medium-08`` drove to room 101 in both alternatives of "if room 101 is shut, skip
it").

Two cases are left alone. Under a Fallback, an alternative after a single leaf (``<Fallback>
<Pick/><Pick/>``, ``<Fallback><MoveTo/><Sequence><MoveTo/>...``) is a retry of that leaf, which
may succeed the second time; so is one after a leaf under single-child elements only (a
``Timeout`` or a ``RetryUntilSuccessful`` around it). And the condition of an IfThenElse (or a
WhileDoElse) is not an alternative: its then branch may begin however it likes.

Leaves are compared by tag and attributes, ``name`` left out (a SubTree by the tree it calls and
its remappings).

The decoder refuses the value that would complete such a start
(:func:`toolkit.model.repeats.previous_alternative`, reading an unfinished document), and the
validator warns about one in any tree (G210, :func:`repeated_starts`, reading a finished one).
"""

from __future__ import annotations

from typing import Callable, Iterable, Mapping, TypeVar

#: controls whose later children are tried when the one before failed
FALLBACKS = frozenset({"Fallback", "ReactiveFallback", "AsyncFallback"})
#: controls that go on with a later child when an earlier one fails (Nav2's RecoveryNode: its
#: recovery; RoundRobin: the next child)
WAYS_ROUND = FALLBACKS | {"RecoveryNode", "RoundRobin"}
#: controls whose second and third children are run one instead of the other, after the first
CONDITIONALS = frozenset({"IfThenElse", "WhileDoElse"})
#: controls whose children (from the one numbered here on) are alternatives to each other
ALTERNATIVES = {**{name: 0 for name in FALLBACKS}, **{name: 1 for name in CONDITIONALS}}

Element = TypeVar("Element")


def first_leaf(element: Element, children_of: Callable[[Element], list]) -> Element:
    """The leaf an element runs first: itself for a leaf, else its first child's first leaf."""
    while children_of(element):
        element = children_of(element)[0]
    return element


def single_leaf(element: Element, children_of: Callable[[Element], list]) -> bool:
    """Is ``element`` one leaf, perhaps under elements with one child each (``<Timeout><Pick/>``)?"""
    while len(children_of(element)) == 1:
        element = children_of(element)[0]
    return not children_of(element)


def step_attributes(attributes: Mapping | Iterable[tuple[str, str]]) -> dict[str, str]:
    """A leaf's attributes as the step they say: all but ``name`` (a mapping or ``(key, value)`` pairs)."""
    pairs = attributes.items() if isinstance(attributes, Mapping) else attributes
    return {key: value for key, value in pairs if key != "name"}


def same_leaf(a: Mapping, b: Mapping) -> bool:
    """Do two leaves' attributes (their tags already equal) say the same step (:func:`step_attributes`)?"""
    return step_attributes(a) == step_attributes(b)


def earlier_starts(root: Element, tag_of: Callable[[Element], str],
                   children_of: Callable[[Element], list]) -> dict[int, tuple[Element, Element, Element]]:
    """For each leaf under ``root`` that begins an alternative with an alternative before it to
    compare with (a Fallback's later child after a composite one, an IfThenElse's else branch):
    ``id(leaf) -> (parent, the earlier alternative's first leaf, leaf)``, in document order of the
    parents. Keyed by id and holding the leaf, as lxml makes new proxies for elements nobody holds.
    Generic over the tree type (lxml elements, the validator's nodes), as
    :func:`toolkit.handover.ran_before` is."""
    found: dict[int, tuple[Element, Element, Element]] = {}

    def visit(element: Element) -> None:
        children = children_of(element)
        start = ALTERNATIVES.get(tag_of(element))
        if start is not None:
            options = children[start:start + 2] if tag_of(element) in CONDITIONALS else children
            for before, after in zip(options, options[1:]):
                if tag_of(element) in FALLBACKS and single_leaf(before, children_of):
                    continue   # a retry of a single leaf
                leaf = first_leaf(after, children_of)
                found[id(leaf)] = (element, first_leaf(before, children_of), leaf)
        for child in children:
            visit(child)

    visit(root)
    return found


def repeated_starts(root: Element, tag_of: Callable[[Element], str], children_of: Callable[[Element], list],
                    attributes_of: Callable[[Element], dict]) -> list[tuple[Element, Element]]:
    """``(parent, leaf)`` for each leaf that begins an alternative under ``root`` with the same
    leaf (tag, and attributes but ``name``: :func:`same_leaf`) as the alternative before it
    (:func:`earlier_starts`), in document order."""
    return [(parent, leaf) for parent, earlier, leaf in earlier_starts(root, tag_of, children_of).values()
            if tag_of(earlier) == tag_of(leaf) and same_leaf(attributes_of(earlier), attributes_of(leaf))]


def describe(leaf_text: str, parent: str) -> str:
    """The message for an alternative whose first leaf (written as ``leaf_text``) repeats the start
    of the one before it under ``parent``."""
    if parent in CONDITIONALS:
        return f"the else branch begins with {leaf_text}, as the then branch does"
    return f"this alternative begins with {leaf_text}, as the one before it did, which has just failed"


def without_way_round(roots: Iterable[Element], tag_of: Callable[[Element], str],
                      children_of: Callable[[Element], list], names) -> list[Element]:
    """For each of ``names`` in turn that some element under ``roots`` is (by ``tag_of``) and none
    of those has a way round, the first such element, in document order. An element has a way
    round when it, or an element around it, is a child of a Fallback before that Fallback's last
    child (when it fails, the Fallback goes on; :data:`WAYS_ROUND`), the first child of an
    ``IfThenElse`` or ``WhileDoElse`` with an else branch, or the child of a ``ForceSuccess`` (the
    tree goes on either way). Generic over the tree type, as :func:`earlier_starts` is; a tree
    type whose SubTree elements lead on to the tree they call (``children_of``) is followed into it."""
    found: dict[str, list[bool]] = {}
    first: dict[str, Element] = {}

    def visit(element: Element, covered: bool) -> None:
        tag = tag_of(element)
        if tag in names:
            found.setdefault(tag, []).append(covered)
            first.setdefault(tag, element)
        children = children_of(element)
        for at, child in enumerate(children):
            visit(child, covered or _stands_in(tag, at, len(children)))

    for root in roots:
        visit(root, False)
    return [first[name] for name in names if name in found and not any(found[name])]


def _stands_in(tag: str, at: int, count: int) -> bool:
    """Does the control ``tag`` go on when its child number ``at`` (of ``count``) fails?"""
    if tag in WAYS_ROUND:
        return at < count - 1
    if tag in CONDITIONALS:
        return at == 0 and count == 3
    return tag == "ForceSuccess"
