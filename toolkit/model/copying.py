"""The copy bias: a one-shot answer leans towards the worked example's shape.

A worked example is chosen because its task is the nearest one in the training split, so its
tree is most often the shape the answer needs (an ``IfThenElse`` where the request says "if it is
there ... if not ..."). The small model reads the example and still writes its habitual shape
(a ``Fallback``). The bias follows the answer down the example's skeleton, the tree of its
element names: while every element the answer has open stands where an element of the same name
stands in the example (same parent, same child number), the element the example has next at
that place is favoured: the tokens that open that element or spell its name get a fixed amount
added to their logits. Where the example has no more children nothing is added, and closings are
never favoured: how many stops a list holds depends on the places the request names, which the
example does not share (a bonus on closings as well changed none of the benchmark's 52 one-shot
trees). Once the answer leaves the example's shape, nothing is added.

Only element names are leaned on. Ports and values come from the request and the
grammar (the example names other places and objects), and the bias only reorders tokens the
grammar allows: it never admits one the mask refused.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache

from .cover import FRAME, CoverGuard, leads_to
from .grammar import between_elements, open_elements

#: a tag name being written at the end of the text: ``<If``
_PARTIAL = re.compile(r"<([A-Za-z_][A-Za-z0-9_]*)$")
#: what the bias asks for where the example has no further child
CLOSE = "/"


@dataclass(frozen=True)
class Skeleton:
    """An element's name and its children's skeletons."""

    name: str
    children: tuple["Skeleton", ...] = ()


@lru_cache(maxsize=64)
def skeleton(document: str) -> Skeleton | None:
    """The skeleton of a document's main tree (the one ``main_tree_to_execute`` names, else the
    first ``<BehaviorTree>``); None when the text is not such a document. It is read with the
    project's hardened parser: a worked example may come from a request, so from anyone."""
    from ..errors import BtgenError
    from ..tree.parse import parse_document

    try:
        doc = parse_document(document)
    except BtgenError:
        return None
    tree = doc.tree(doc.main_tree_to_execute) if doc.main_tree_to_execute else None
    tree = tree or (doc.trees[0] if doc.trees else None)
    if tree is None or not tree.children:
        return None

    def build(node) -> Skeleton:
        return Skeleton(node.tag, tuple(build(child) for child in node.children))

    return build(tree.children[0])


def next_in_example(text: str, example: Skeleton) -> str | None:
    """The name of the element the example has where ``text`` (an unfinished answer) stands next,
    :data:`CLOSE` when the example closes the element there, or None when the answer has left the
    example's shape (or is not between elements or inside a tag name)."""
    partial = _PARTIAL.search(text)
    body = text[:partial.start()] if partial else text.removesuffix("<")
    if not between_elements(body):
        return None
    stack = open_elements(body)
    if len(stack) < 2 or tuple(name for name, _ in stack[:2]) != FRAME:
        return None
    if len(stack) == 2:
        return example.name if stack[1][1] == 0 else CLOSE
    node = example
    for depth, (name, _) in enumerate(stack[2:]):
        if depth:
            index = stack[depth + 1][1] - 1   # this element is its parent's latest child
            if index >= len(node.children):
                return None
            node = node.children[index]
        if node.name != name:
            return None
    count = stack[-1][1]
    return node.children[count].name if count < len(node.children) else CLOSE


class CopyBias:
    """The tokens that go on the way the worked example's skeleton goes."""

    def __init__(self, tokens: CoverGuard):
        """``tokens``: the cover guard of the same vocabulary, whose token classes (openers and
        names) the bias reuses."""
        self.tokens = tokens
        self._cache: dict[tuple[str, str, str], list[int]] = {}

    def boosted(self, text: str, example: Skeleton | None) -> list[int]:
        """Ids of the tokens that write the element :func:`next_in_example` names from the end of
        ``text`` (none where it says :data:`CLOSE` or None)."""
        if example is None:
            return []
        wanted = next_in_example(text, example)
        if wanted is None or wanted == CLOSE:
            return []
        partial = _PARTIAL.search(text)
        where = "name" if partial else "bare" if text.endswith("<") else "between"
        return self._writing(where, partial.group(1) if partial else "", wanted)

    def _writing(self, where: str, so_far: str, wanted: str) -> list[int]:
        """The tokens that write the element name ``wanted`` from ``where``: between
        elements, after a bare ``<``, or inside a tag name begun as ``so_far``. Looked up once
        per case: a scan of the vocabulary's names takes milliseconds, a step has fewer."""
        key = (where, so_far, wanted)
        if key not in self._cache:
            tokens = self.tokens
            if where == "name":
                found = [i for i, piece in tokens.named if leads_to(so_far + piece, wanted)]
            elif where == "bare":
                found = [i for i, piece in tokens.named if leads_to(piece, wanted)]
            else:
                found = [i for i, piece in tokens.opening if leads_to(piece, wanted)]
            self._cache[key] = found
        return self._cache[key]
