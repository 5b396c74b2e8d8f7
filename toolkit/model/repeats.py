"""No leaf said twice: world values that would make a node repeat itself are refused while decoding.

A small model that has just written ``<MoveTo location="hall_east_end"/>`` finds the same tokens
likely again, and the grammar (context-free: any offered value in any place) lets it write them.
Two kinds of repetition are never what a task means, and :class:`RepeatGuard` refuses the value
that would complete them:

* **a leaf repeating its previous sibling in a sequence**: the same action with the same ports
  right after itself (``MoveTo hall_east_end`` twice, ``MoveArmTo bin_blue`` twice). In a
  Sequence the second one re-does what the first has just done. The guard acts on the last
  attribute the previous sibling had, when every attribute before it is the same, and only on
  world values (a port's declared ``values``: locations, objects, poses), so that numbers, text
  and pointers stay free. Under a Fallback a repeat is a retry (``<Fallback><Pick/><Pick/>``),
  so fallbacks and the other controls are left alone;
* **a node naming one world value in two ports**: ``<Stack object="red_large" on="red_large"/>``,
  a path from a place to itself. A value another attribute of the same element already holds is
  refused where the port's values include it.

Like :class:`~toolkit.model.dataflow.PointerGuard` it narrows the grammar's mask, never widens
it: every tree the decoder writes is still one the grammar (and so the validator) accepts, and
the validator still accepts the trees it refuses. A value is refused by refusing each token that
leads only to refused values (a token may end a value's prefix, the value, or run on past its
closing quote), so jump-forward, which follows the grammar alone, cannot complete one either.
"""

from __future__ import annotations

from .textscan import ANY_TAG, ATTRIBUTE, TokenIndex, open_value

#: controls whose children run one after the other, each once: a repeat there re-does the same thing
SEQUENCES = frozenset({"Sequence", "ReactiveSequence", "SequenceWithMemory", "AsyncSequence"})


def port_values(actions) -> dict[str, dict[str, frozenset]]:
    """``action name -> port name -> its world values`` for the offered actions' ports that declare any."""
    found: dict[str, dict[str, frozenset]] = {}
    for action in actions:
        for port in action.ports:
            values = frozenset(v for v in (getattr(port, "values", None) or ()) if v)
            if values:
                found.setdefault(action.name, {})[port.name] = values
    return found


def previous_sibling(text: str) -> tuple[str, str, list[tuple[str, str]]] | None:
    """``(parent, name, attributes)`` of the last element closed in the innermost element still open
    at the end of ``text`` (an unfinished document ending between elements), when that is a leaf."""
    # a frame per open element: [name, the last child closed in it: (name, attributes, leaf?) or None]
    frames: list[list] = [["", None]]
    for tag in ANY_TAG.finditer(text):
        closing, name, attributes, empty = tag.groups()
        if closing:
            if len(frames) > 1:
                done = frames.pop()
                frames[-1][1] = (done[0], "", False)
            continue
        if empty:
            frames[-1][1] = (name, attributes, True)
        else:
            frames.append([name, None])
    parent, last = frames[-1]
    if last is None or not last[2]:
        return None
    return parent, last[0], ATTRIBUTE.findall(last[1])


class RepeatGuard:
    """Which tokens may not come next inside a world value, given the text so far."""

    def __init__(self, tokens: TokenIndex | list[str]):
        """``tokens``: the tokenizer's texts by id, or a :class:`TokenIndex` of them already built
        (the decoder shares its pointer guard's)."""
        self.index = tokens if isinstance(tokens, TokenIndex) else TokenIndex(tokens)

    def refused_values(self, text: str, values: dict) -> tuple[str, frozenset, frozenset] | None:
        """``(value so far, the port's values, the refused ones)`` when ``text`` ends inside a world
        value that may not take some of its values; else None."""
        if text.rfind("<") <= text.rfind(">"):
            return None
        found = open_value(text)
        if found is None:
            return None
        opened, offset = found
        name, attributes, port, typed = opened.groups()
        allowed = values.get(name, {}).get(port)
        if not allowed or typed.startswith("{"):
            return None
        written = ATTRIBUTE.findall(attributes)
        refused = {value for attribute, value in written if attribute != "name" and value in allowed}
        sibling = previous_sibling(text[:offset + opened.start()])
        if sibling is not None:
            parent, sibling_name, sibling_attributes = sibling
            same_so_far = sibling_attributes[:len(written)] == written
            if parent in SEQUENCES and sibling_name == name and same_so_far \
                    and len(sibling_attributes) == len(written) + 1 and sibling_attributes[-1][0] == port:
                refused.add(sibling_attributes[-1][1])
        refused &= allowed
        if not refused or refused == allowed:
            return None  # nothing to refuse, or nothing left to write
        return typed, allowed, frozenset(refused)

    def rule(self, text: str, values: dict) -> tuple[str, list[int]] | None:
        """None (no say) or ``("refuse", ids)`` for the token after ``text``."""
        found = self.refused_values(text, values)
        if found is None:
            return None
        typed, allowed, refused = found
        kept = [v for v in allowed if v not in refused and v.startswith(typed)]
        ids: set[int] = set()
        for value in refused:
            if not value.startswith(typed):
                continue
            for piece in self.index.texts_toward(value[len(typed):] + '"'):
                if not any(_leads_to(typed + piece, v) for v in kept):
                    ids.update(self.index.ids(piece))
        return ("refuse", sorted(ids)) if ids else None


def _leads_to(written: str, value: str) -> bool:
    """Can a value whose text so far is ``written`` (perhaps run on past its closing quote) be ``value``?"""
    quote = written.find('"')
    if quote < 0:
        return value.startswith(written)
    return written[:quote] == value


def find_repeats(text: str, values: dict) -> list[str]:
    """What the guard refuses, found in a finished document ``text``: one line per leaf that repeats
    its previous sibling in a sequence, its last attribute a world value, and per node naming one
    world value in two ports (``values`` as from :func:`port_values`). Empty for the decoder's trees."""
    from ..tree.xmlsafe import parse_xml

    found = []
    for parent in parse_xml(text).iter():
        children = [child for child in parent if isinstance(child.tag, str)]
        for before, element in zip([None] + children, children):
            ports = values.get(element.tag, {})
            named = [(k, v) for k, v in element.attrib.items() if k != "name" and v in ports.get(k, ())]
            for i, (port, value) in enumerate(named):
                if any(v == value for _, v in named[:i]):
                    found.append(f"{element.tag} names {value} twice ({port})")
            last = list(element.attrib.items())[-1:]
            if parent.tag in SEQUENCES and before is not None and len(before) == 0 and len(element) == 0 \
                    and before.tag == element.tag and list(before.attrib.items()) == list(element.attrib.items()) \
                    and last and last[0][1] in ports.get(last[0][0], ()):
                found.append(f"{element.tag} {dict(element.attrib)} repeats its previous sibling")
    return found
