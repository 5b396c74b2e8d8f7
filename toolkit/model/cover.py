"""The cover guard: a new tree's top sequence may not close while an offered action is still unused.

A request whose action list names what the task needs (``actions_needed``: a benchmark task,
``btgen generate --actions``; not a whole palette or a list with distractors) wants a tree that
uses every one: of the 52 benchmark tasks, 51 reference trees use every action and condition of
their list. The small model often stops early instead: ``Pick`` and ``MoveArmTo`` for "carry it
over the bin and just let go", with the ``OpenGripper`` of the list never written; the battery
check of "check the battery, then drive to packing" with no drive after it.

So when the model's next token would close the top node, that node is a sequence
(:data:`~toolkit.model.repeats.SEQUENCES`), and an offered action (:data:`REQUIRED_KINDS`) still
has no element, the decoder writes the opening of a missing action's tag instead (the opening
token the model scores best among those that lead to one, and the rest of that name), and the
model goes on with its ports under the grammar. Anywhere else the model writes what it chooses:
the guard only redirects a close, so it never reorders the steps the model wrote. Controls and
decorators of the list do not count (a missing ``RoundRobin`` is a different tree, not a missing
step), and neither do conditions (see :data:`REQUIRED_KINDS`).

A top node of another kind (a Fallback guarding the battery) cannot take the missing step as one
more child: that would only be another alternative. For such a tree, :func:`wrapped_prefix` puts
the finished top node into a new ``<Sequence>`` and returns the text up to its end, for the
decoder to go on from (``prefix`` of :meth:`~toolkit.model.decode.Decoder.sample`), under the
same guard.

The decoder lifts the guard inside the closing reserve, so the closing guarantee holds.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Sequence

from .grammar import between_elements, open_elements
from .repeats import SEQUENCES
from .textscan import TokenIndex

#: the frame's element names above the top node
FRAME = ("root", "BehaviorTree")


#: the kinds of offered node the top sequence waits for. Not conditions: one written as the last
#: step only checks what the steps before did (an ``IsHolding`` after the ``Place`` fails the tree);
#: a check belongs before the step it guards, which a missing one is not put in to be
REQUIRED_KINDS = ("action", "subtree")


def required_leaves(actions: Sequence) -> tuple[str, ...]:
    """The names of the offered actions and subtrees (:data:`REQUIRED_KINDS`), in order, once each."""
    names: list[str] = []
    for action in actions:
        name = getattr(action, "name", None)
        if name and getattr(action, "kind", "action") in REQUIRED_KINDS and name not in names:
            names.append(name)
    return tuple(names)


def unused(text: str, names: Sequence[str]) -> list[str]:
    """Those of ``names`` with no element in ``text``."""
    return [name for name in names if not re.search(r"<" + re.escape(name) + r"[\s/>]", text)]


def openable(text: str, missing: Sequence[str], policy=None) -> tuple[tuple[str, ...], bool]:
    """The leaves the guard opens after ``text`` for the ``missing`` ones, and whether they are
    set-up steps instead: those of ``missing`` that the repeat policy's rules let follow what ran
    before (:meth:`~toolkit.model.repeats.RepeatPolicy.fits`, read even where the repeat guard has
    no value to refuse); where they let none, the offered set-up steps those take from
    (:func:`toolkit.handover.takes`) that may follow it, so a ``Stack`` still missing after a
    ``Place`` (nothing held) gets its ``Pick`` first and follows it at the next close; where
    neither fits, the missing ones, as without a policy."""
    if policy is None:
        return tuple(missing), False
    fitting = tuple(name for name in missing if policy.fits(text, name))
    if fitting:
        return fitting, False
    setups = tuple(dict.fromkeys(step for name in missing for step in sorted(policy.takes(name))
                                 if (not policy.names or step in policy.names) and policy.fits(text, step)))
    return (setups, True) if setups else (tuple(missing), False)


@dataclass(frozen=True)
class Redirect:
    """Where the top sequence stands with actions still unused: the tokens that would close it now,
    and the tokens that open one of the ``missing`` actions instead (or, where the repeat guard lets
    none follow, a set-up step of one: :func:`openable`), each with the tag text it writes."""

    closing: frozenset
    openers: tuple
    missing: tuple
    #: the openers lead to set-up steps of the missing actions, not to the missing ones themselves
    setup: bool = False


class CoverGuard:
    """Steers the top sequence away from closing while offered actions are unused."""

    def __init__(self, tokens: TokenIndex | list[str]):
        index = tokens if isinstance(tokens, TokenIndex) else TokenIndex(tokens)
        texts = index.token_texts
        stripped = [t.lstrip(WHITESPACE) for t in texts]
        #: between elements: tokens that start a closing tag, perhaps after line breaks and indentation
        self.closing = frozenset(i for i, t in enumerate(stripped) if t.startswith("</"))
        #: between elements: tokens that start an opening tag, with the tag's text after ``<``
        self.opening = tuple((i, t[1:]) for i, t in enumerate(stripped) if t.startswith("<") and not t.startswith("</"))
        #: after a bare ``<``: tokens that make it a closing tag, and those that go on with a name
        self.slash = frozenset(i for i, t in enumerate(texts) if t.startswith("/"))
        self.named = tuple((i, t) for i, t in enumerate(texts) if t[:1].isalpha() or t[:1] == "_")
        #: every token that can close an element somewhere: the guard looks closer only after one
        self.closers = self.closing | self.slash

    def redirect(self, text: str, required: Sequence[str], policy=None) -> Redirect | None:
        """None, or the :class:`Redirect` for the token after ``text`` when ``text`` stands between
        the children of the top sequence (or right after a ``<`` there) and one of ``required`` has no
        element yet. With ``policy`` (the repeat guard's), the leaves it opens are those
        :func:`openable` there."""
        if not required:
            return None
        bare = text.endswith("<")
        body = text[:-1] if bare else text
        if not between_elements(body):
            return None
        stack = open_elements(body)
        if len(stack) != 3 or tuple(name for name, _ in stack[:2]) != FRAME:
            return None
        top, children = stack[2]
        missing = tuple(unused(body, required)) if top in SEQUENCES and children >= 1 else ()
        if not missing:
            return None
        closing, candidates = (self.slash, self.named) if bare else (self.closing, self.opening)
        opened, setup = openable(body, missing, policy)
        openers = tuple((i, so_far) for i, so_far in candidates if any(leads_to(so_far, n) for n in opened))
        return Redirect(closing, openers, opened, setup) if openers else None

    @staticmethod
    def instead(redirect: Redirect, scores) -> tuple[int, str] | None:
        """The opener to write instead of a closing token: the best-scored of ``redirect.openers``
        under ``scores`` (one row of logits, the grammar's mask applied), and the rest of the tag
        name after it (the first missing leaf it can lead to). None when the grammar allows none."""
        import torch

        ids = torch.tensor([i for i, _ in redirect.openers])
        picked = scores[ids]
        if not torch.isfinite(picked).any():
            return None
        token, so_far = redirect.openers[int(torch.argmax(picked))]
        name = next(n for n in redirect.missing if leads_to(so_far, n))
        return token, name[len(so_far):] if len(so_far) < len(name) else ""


#: what may stand between elements
WHITESPACE = " \n\t"


def leads_to(so_far: str, name: str) -> bool:
    """Can a tag whose text after ``<`` is ``so_far`` be ``<name``? (The copy bias asks too.)"""
    if len(so_far) <= len(name):
        return name.startswith(so_far)
    return so_far.startswith(name) and not (so_far[len(name)].isalnum() or so_far[len(name)] == "_")


#: the main tree's opening tag, the line break and indentation after it, and the top node's tag
_TOP = re.compile(r'(<BehaviorTree\b[^>]*>)(\s*?\n?)([ \t]*)<([A-Za-z_][A-Za-z0-9_]*)')


def top_name(text: str) -> str | None:
    """The tag of the main tree's top node in a document ``text``, or None."""
    found = _TOP.search(text)
    return found.group(4) if found else None


def wrapped_prefix(text: str) -> str | None:
    """For a finished document whose top node is not a sequence: the same text up to the end of
    that node, inside a new ``<Sequence>`` left open, each of its lines indented one step more.
    None when the top node is a sequence already or the document has no main tree."""
    head = _TOP.search(text)
    end = text.rfind("</BehaviorTree>")
    if head is None or end < head.end() or head.group(4) in SEQUENCES:
        return None
    indent = head.group(3)
    step = "  "
    body = text[head.start(4) - 1:end].rstrip(" \t\n")
    lines = body.split("\n")
    shifted = [lines[0]] + [step + line if line.strip() else line for line in lines[1:]]
    return (text[:head.start(4) - 1] + "<Sequence>\n" + indent + step + "\n".join(shifted)
            + "\n" + indent + step)
