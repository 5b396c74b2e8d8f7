"""Data flow by construction: an input port's ``{key}`` names a key an earlier node has written.

The grammar (:mod:`toolkit.model.grammar`) is context-free, so it lets any input port take any
``{key}``; whether a node has written that key first depends on the text so far. The text order
of a BT.CPP document is its tick order (pre-order), so "written first" means "bound to an output
port of an element earlier in the text" (the validator's G201/G207 rule) *on every path that
reaches the read* (G208, the rules of :mod:`toolkit.verify.flow`: a Fallback's second child may
run before its first one wrote anything). :class:`PointerGuard`
applies that rule to each decoding step, after the grammar's mask: inside an input port's value it
refuses the tokens that would start or continue a pointer to a key nothing has written yet, or
that an output of another type wrote (a ``location`` is not an ``object``; ``string`` ports go
with any type), so with nothing suitable written the value is a literal (a known location, an
object, a number). A scenario's blackboard starts empty, so a tree decoded this way never fails
a ``getInput`` on a missing key. The validator's own data flow (:mod:`toolkit.verify.graph`)
works on parsed documents; here the text is an unfinished document, hence the tag patterns.

Repair answers are not guarded: they are spliced into a running tree whose blackboard already
holds keys the repair may read.
"""

from __future__ import annotations

import re

from ..verify import flow
from .textscan import ANY_TAG, ATTRIBUTE, OPEN_VALUE, TAIL, TokenIndex

_POINTER = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)\}")
#: port types that hold any value (BT.CPP converts strings on read)
_ANY_TYPES = {"", "string", "any", "AnyTypeAllowed"}


def port_signatures(actions) -> dict[str, dict[str, tuple[str, str]]]:
    """``action name -> port name -> (direction, type)`` for the offered actions (ActionSpec list)."""
    return {a.name: {p.name: (getattr(p, "direction", "input"), str(getattr(p, "type", "string") or ""))
                     for p in a.ports} for a in actions}


def _writes(name: str, attributes: str, ports: dict) -> frozenset:
    """(key, type) pairs an element's output (or inout) ports bind."""
    element = ports.get(name, {})
    found = set()
    for attribute, value in ATTRIBUTE.findall(attributes):
        pointer = _POINTER.fullmatch(value)
        direction, type_name = element.get(attribute, ("", ""))
        if pointer and direction in ("output", "inout"):
            found.add((pointer.group(1), type_name))
    return frozenset(found)


def written_keys(text: str, ports: dict, wanted_type: str = "") -> set[str]:
    """Keys certain to be written when the next element after ``text`` (an unfinished document)
    starts, on every path that reaches it, bound to output (or inout) ports of a type an input port
    of ``wanted_type`` can read."""
    # a frame per open element: [kind, what it started with (plus its own writes), its children's success sets]
    frames: list[list] = [[flow.SEQUENCE, frozenset(), frozenset(), []]]
    for tag in ANY_TAG.finditer(text):
        closing, name, attributes, empty = tag.groups()
        if closing:
            if len(frames) == 1:
                continue
            kind, start, base, outs = frames.pop()
            frames[-1][3].append(flow.success_set(kind, start if kind == flow.LOOP else base, outs))
            continue
        kind, _, parent_base, parent_outs = frames[-1]
        start = flow.child_entry(kind, parent_base, parent_outs)
        writes = _writes(name, attributes, ports)
        if empty:
            parent_outs.append(start | writes)
        else:
            frames.append([flow.kind_of(name), start, start | writes, []])
    kind, _, base, outs = frames[-1]
    return {key for key, type_name in flow.child_entry(kind, base, outs)
            if type_name == wanted_type or {type_name, wanted_type} & _ANY_TYPES}


def _input_type(ports: dict, element: str, attribute: str) -> str | None:
    """The type of ``element``'s input port ``attribute``; None when it is not an input port."""
    direction, type_name = ports.get(element, {}).get(attribute, ("", ""))
    return type_name if direction == "input" else None


class PointerGuard:
    """Which tokens may come next inside an input port's value, given the keys written so far."""

    def __init__(self, token_texts: list[str]):
        self.token_texts = token_texts
        #: token ids by text, shared with the decoder's other guard (:class:`~toolkit.model.repeats.RepeatGuard`)
        self.index = TokenIndex(token_texts)
        # tokens that may open a pointer: the text before their first "{" could end a value's opening
        # (nothing, '"', '="', ' port="'); grouped by that text, which decides where the "{" lands
        self._openers: dict[str, list[tuple[int, str]]] = {}
        for token_id, text in enumerate(token_texts):
            brace = text.find("{")
            if brace < 0:
                continue
            before = text[:brace]
            if before and not before.endswith('"') or set(before) & set("<>{}"):
                continue
            self._openers.setdefault(before, []).append((token_id, text[brace:]))

    def rule(self, text: str, ports: dict) -> tuple[str, list[int]] | None:
        """None (no say), ``("refuse", ids)`` or ``("only", ids)`` for the token after ``text``."""
        if text.rfind("<") <= text.rfind(">"):
            return None  # between elements: a pointer starts only inside a tag
        tail = text[max(0, len(text) - TAIL):]
        opened = OPEN_VALUE.search(tail)
        written = None
        if opened is not None and opened.group(4):
            value = opened.group(4)
            wanted = _input_type(ports, opened.group(1), opened.group(3))
            if not (value.startswith("{") and "}" not in value) or wanted is None:
                return None  # a literal, a closed pointer, or a value the guard has no say over
            written = written_keys(text[:len(text) - len(tail) + opened.start()], ports, wanted)
            return "only", self._continuations(value[1:], written)
        refused: list[int] = []
        for before, openers in self._openers.items():
            at_value = OPEN_VALUE.search(tail + before)
            wanted = None if at_value is None or at_value.group(4) else \
                _input_type(ports, at_value.group(1), at_value.group(3))
            if wanted is None:
                continue  # the "{" would not start an input port's value
            if written is None:  # every group opens the same attribute, so one look back serves all
                written = written_keys(text[:len(text) - len(tail) + at_value.start()], ports, wanted)
            refused.extend(i for i, pointer in openers if not _may_start(pointer, written))
        return ("refuse", refused) if refused else None

    def _continuations(self, typed: str, written: set[str]) -> list[int]:
        """Tokens that continue the key ``typed`` towards a written key and its ``}`` (and beyond)."""
        allowed: set[int] = set()
        for key in written:
            if not key.startswith(typed):
                continue
            for piece in self.index.texts_toward(key[len(typed):] + "}"):
                allowed.update(self.index.ids(piece))
        return sorted(allowed)


def _may_start(token_text: str, written: set[str]) -> bool:
    """Can a value starting with ``token_text`` (which starts with ``{``) point to a written key?"""
    body = token_text[1:]
    if "}" in body:
        return body[:body.index("}")] in written
    return any(key.startswith(body) for key in written)
