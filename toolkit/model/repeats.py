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
  and pointers stay free. In a sequence, the previous sibling is what ran right before, through
  sequences (:func:`previous_sibling`): the last leaf of a sequence just closed, and for a
  sequence's first child the leaf before that sequence. In a new tree, a repeat under a Fallback is a retry
  (``<Fallback><Pick/><Pick/>``) and is left alone, as under the other controls. In a repair
  (:func:`repeat_policy` ``repair``) the guard does more, since the leaf has just failed and a
  repair that only says it again (``<Fallback><OpenDoor/><OpenDoor/>``, the embedded model's
  answer to a jammed door) has no new way round: a Fallback's child may not repeat its previous
  sibling either (a retry is a ``RetryUntilSuccessful``, whose spent attempts the repair request
  shows), and an action whose copy its tag alone decides (no ports, as ``GoToDock``, or only
  ports with one value to take, as ``OpenDoor`` where the world has one door) is refused at its
  tag, where refusing the value would leave nothing to write. New trees keep the value rule
  only: refused a second ``GoToDock`` at its tag, the one-shot adapter nested ``ReactiveSequence``
  after ``ReactiveSequence`` of ``GoToDock`` instead (nav-easy-10, measured);
* **an alternative that begins as the one before it did**: a Fallback's later child (after a
  composite one) or an IfThenElse's else branch whose first leaf would be the first leaf of the
  alternative before it (:mod:`toolkit.alternatives`, :func:`previous_alternative`) only says
  that step again, in new trees and repairs alike: zero-shot ``nav-medium-08`` drove to room 101
  in both alternatives of "if room 101 is shut, skip it", and one-shot the same in both
  branches of an ``IfThenElse``. The value that would complete it is refused, as for a repeat;
* **a node naming one world value in two ports**: ``<Stack object="red_large" on="red_large"/>``,
  a path from a place to itself. A value another attribute of the same element already holds is
  refused where the port's values include it;
* **a step that ignores the set-up it follows**: right after ``<Pick object="yellow_large"/>`` in a
  sequence, a ``Place`` or ``Stack`` (whose palette ``after`` names ``Pick`` with the shared port
  ``object``) is of the cube in the gripper, so its ``object`` may take only ``yellow_large``
  (:attr:`RepeatPolicy.setups`, new trees only). Where that step cannot take the held value at
  all (the stated stacking, :mod:`toolkit.generators.stacks`, never puts the tower's base on
  anything), its tag is refused there: the zero-shot adapter picked the base of "a tower in zone
  B" and stacked the middle cube, never picked, on it. Nor may a step that holds something for a
  later one (:meth:`RepeatPolicy.holds`: ``Pick``) follow another of its name in a sequence: the
  zero-shot adapter picked a tower's base and then its middle cube, the base still in the gripper.
  And a step that takes the held value (:meth:`RepeatPolicy.takes`) may not come right after one
  that has just taken it: after ``Place`` the gripper is empty, and the adapter's next answer
  placed the middle cube and then stacked the top one, never picked, on it. These pairs are read
  as :mod:`toolkit.handover` reads them, as the validator's G209 does.

Like :class:`~toolkit.model.dataflow.PointerGuard` it narrows the grammar's mask, never widens
it: every tree the decoder writes is still one the grammar (and so the validator) accepts, and
the validator still accepts the trees it refuses. A value is refused by refusing each token that
leads only to refused values (a token may end a value's prefix, the value, or run on past its
closing quote), so jump-forward, which follows the grammar alone, cannot complete one either.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from ..alternatives import ALTERNATIVES, CONDITIONALS, FALLBACKS, describe, repeated_starts, step_attributes
from ..handover import SEQUENCES, follows, handover, holds, leaf_text, ran_before, takes
from ..porttypes import NUMBER_TYPES
from .textscan import ANY_TAG, ATTRIBUTE, TokenIndex, open_value


def port_values(actions) -> dict[str, dict[str, frozenset]]:
    """``action name -> port name -> its world values`` for the offered actions' ports that declare any.
    A number port's values (the quantities a description states, :mod:`toolkit.generators.quantities`)
    are not world values: waiting a second twice in a row is no slip of the pen."""
    found: dict[str, dict[str, frozenset]] = {}
    for action in actions:
        for port in action.ports:
            if getattr(port, "type", "string") in NUMBER_TYPES:
                continue
            values = frozenset(v for v in (getattr(port, "values", None) or ()) if v)
            if values:
                found.setdefault(action.name, {})[port.name] = values
    return found


#: an element's tag being written at the end of a text: (name so far)
OPEN_TAG = re.compile(r"<([A-Za-z_][A-Za-z0-9_]*)?$")


@dataclass(frozen=True)
class RepeatPolicy:
    """What the repeat guard refuses for one request's actions."""

    #: action -> port -> its world values (:func:`port_values`)
    values: dict
    #: actions refused at their tag after a copy of themselves (repairs): action -> port -> the one
    #: value it can take (empty: no ports)
    fixed: dict = field(default_factory=dict)
    #: every tag the request can write (actions and built-ins): what a refused tag's tokens may still lead to
    names: frozenset = frozenset()
    #: parents under which a child may not repeat its previous sibling
    scopes: frozenset = SEQUENCES
    #: action -> its set-up step -> the ports they share (the palette's ``after``,
    #: :func:`~toolkit.model.placement.setup_steps`): right after its set-up in a sequence, a step's
    #: shared ports take the set-up's values
    setups: dict = field(default_factory=dict)

    def held(self, parent: str, sibling: tuple[str, list] | None, name: str) -> dict[str, str]:
        """``port -> value`` that an element ``name`` written right after ``sibling`` (its name and
        attributes) under ``parent`` must take from it: the world values of the ports it shares with
        its set-up step (``Place`` after ``Pick object="red_small"``: ``{"object": "red_small"}``)."""
        if sibling is None or parent not in SEQUENCES:
            return {}
        sibling_name, attributes = sibling
        shared = self.setups.get(name, {}).get(sibling_name)
        if not shared:
            return {}
        given = dict(attributes)
        return {port: given[port] for port in shared
                if given.get(port) and not given[port].startswith("{") and port in self.values.get(sibling_name, {})
                and given[port] in self.values[sibling_name][port]}

    def holds(self, name: str) -> bool:
        """Does a step ``name`` hold something a later step takes (:func:`toolkit.handover.holds`)?"""
        return holds(self.setups, name)

    def takes(self, name: str) -> frozenset:
        """The set-ups whose held value a step ``name`` takes (:func:`toolkit.handover.takes`)."""
        return takes(self.setups, name)

    def fits(self, text: str, name: str) -> bool:
        """Can an element ``name`` come right after ``text`` (an unfinished document ending between
        elements) as far as its set-up is concerned: does each value it must take from its previous
        sibling (:meth:`held`) stand among the values its port offers, and is the previous sibling,
        in a sequence, neither a step that holds something (:meth:`holds`) of the same name (a second
        ``Pick`` while the first cube is still in the gripper) nor, for a step that takes what its
        set-up holds (:meth:`takes`), one that has just taken it (``Stack`` right after ``Place``,
        nothing picked in between)?"""
        sibling = previous_sibling(text)
        if sibling is None:
            return True
        parent, sibling_name, attributes = sibling
        if parent in SEQUENCES and follows(self.setups, sibling_name, name):
            return False
        ports = self.values.get(name, {})
        return all(port not in ports or value in ports[port]
                   for port, value in self.held(parent, (sibling_name, attributes), name).items())


def repeat_policy(actions, repair: bool = False, setups: dict | None = None) -> RepeatPolicy:
    """The policy for ``actions`` (the request's, as grounded for it). ``repair``: a Fallback's
    child may not repeat its previous sibling either, and a leaf whose tag decides its copy is
    refused at the tag (see the module docstring). ``setups``: the palette's set-up pairs
    (:func:`~toolkit.model.placement.setup_steps`), for new trees."""
    from .grammar import CONTROLS, DECORATORS, LEAVES

    values = port_values(actions)
    fixed = {}
    for action in actions if repair else ():
        if getattr(action, "kind", "action") not in ("action", "condition"):
            continue
        ports = {port.name: values.get(action.name, {}).get(port.name, frozenset()) for port in action.ports}
        if all(len(found) == 1 for found in ports.values()):
            fixed[action.name] = {name: next(iter(found)) for name, found in ports.items()}
    names = frozenset(a.name for a in actions) | {name for name, *_ in CONTROLS} | set(DECORATORS) | set(LEAVES)
    return RepeatPolicy(values, fixed, names, SEQUENCES | FALLBACKS if repair else SEQUENCES,
                        {} if repair else dict(setups or {}))


def _policy(values) -> RepeatPolicy:
    """``values`` as a :class:`RepeatPolicy` (a bare :func:`port_values` mapping: world values only)."""
    return values if isinstance(values, RepeatPolicy) else RepeatPolicy(values)


def _is_copy(fixed: dict, name: str, attributes: list[tuple[str, str]]) -> bool:
    """Is any element ``name`` a copy of a leaf ``name`` with ``attributes``: its tag fixes every port to that value?"""
    ports = fixed.get(name)
    return ports is not None and all(ports.get(port) == value for port, value in attributes if port != "name")


def previous_sibling(text: str) -> tuple[str, str, list[tuple[str, str]]] | None:
    """``(parent, name, attributes)`` of the last element closed in the innermost element still open
    at the end of ``text`` (an unfinished document ending between elements), when that is a leaf.
    Under a sequence, a closed sequence whose last step is a leaf stands for that leaf: when it
    succeeds, that leaf ran last (``<Sequence><Pick .../><Place .../></Sequence>`` then ``<Stack``
    is a ``Stack`` right after a ``Place``); and the first child of a sequence under a sequence
    comes right after what ran before that sequence (``<Pick .../><Sequence><Pick``), as
    :func:`toolkit.handover.ran_before` reads a finished tree."""
    # a frame per open element: [name, the last child closed in it: (name, attributes, leaf?) or None,
    # its own attributes]
    frames: list[list] = [["", None, ""]]
    for tag in ANY_TAG.finditer(text):
        closing, name, attributes, empty = tag.groups()
        if closing:
            if len(frames) > 1:
                done = frames.pop()
                if done[1] is None:   # <Place ...></Place>: a leaf written as a pair, as a parser reads it
                    frames[-1][1] = (done[0], done[2], True)
                    continue
                ends = done[1] if done[0] in SEQUENCES and done[1][2] else None
                frames[-1][1] = ends if ends is not None and frames[-1][0] in SEQUENCES else (done[0], "", False)
            continue
        if empty:
            frames[-1][1] = (name, attributes, True)
        else:
            frames.append([name, None, attributes])
    parent, last, _ = frames[-1]
    depth = len(frames) - 1
    while last is None and depth > 1 and frames[depth][0] in SEQUENCES and frames[depth - 1][0] in SEQUENCES:
        depth -= 1   # a sequence's first child runs right after what ran before that sequence
        last = frames[depth][1]
    if last is None or not last[2]:
        return None
    return parent, last[0], ATTRIBUTE.findall(last[1])


def previous_alternative(text: str) -> tuple[str, list[tuple[str, str]]] | None:
    """``(name, attributes)`` of the leaf that a leaf written next, after ``text`` (an unfinished
    document ending between elements), may not repeat (:mod:`toolkit.alternatives`): when it
    would be the first leaf of a Fallback's later child, the first leaf of the child before it,
    unless that child is a single leaf (perhaps under single-child elements: a retry); when it
    would be the first leaf of an IfThenElse's else branch, the first leaf of the then branch.
    None anywhere else. It reads as :func:`toolkit.alternatives.earlier_starts` reads a finished
    tree."""
    # a frame per open element: [name, per child closed so far (its first leaf's name and
    # attributes, single leaf?), the element's own attributes]
    frames: list[list] = [["", [], ""]]
    for tag in ANY_TAG.finditer(text):
        closing, name, attributes, empty = tag.groups()
        if closing:
            if len(frames) > 1:
                done = frames.pop()
                if done[1]:
                    first_name, first_attributes, single = done[1][0]
                    frames[-1][1].append((first_name, first_attributes, single and len(done[1]) == 1))
                else:   # a leaf written as a pair (<Place ...></Place>) is a leaf, as a parser reads it
                    frames[-1][1].append((done[0], ATTRIBUTE.findall(done[2]), True))
            continue
        if empty:
            frames[-1][1].append((name, ATTRIBUTE.findall(attributes), True))
        else:
            frames.append([name, [], attributes])
    for parent in reversed(frames[1:]):
        at = len(parent[1])   # the child number the next leaf (or the element holding it) takes
        start = ALTERNATIVES.get(parent[0])
        if start is not None and at > start:
            if parent[0] in CONDITIONALS and at != 2:
                return None
            name, attributes, single = parent[1][at - 1]
            return None if single and parent[0] in FALLBACKS else (name, attributes)
        if at:
            return None   # not the first leaf of this element, so of nothing above it either
    return None


class RepeatGuard:
    """Which tokens may not come next inside a world value, given the text so far."""

    def __init__(self, tokens: TokenIndex | list[str]):
        """``tokens``: the tokenizer's texts by id, or a :class:`TokenIndex` of them already built
        (the decoder shares its pointer guard's)."""
        self.index = tokens if isinstance(tokens, TokenIndex) else TokenIndex(tokens)

    def refused_values(self, text: str, values) -> tuple[str, frozenset, frozenset] | None:
        """``(value so far, the port's values, the refused ones)`` when ``text`` ends inside a world
        value that may not take some of its values; else None. ``values``: a :class:`RepeatPolicy`
        (or a bare :func:`port_values` mapping, sequences only)."""
        if text.rfind("<") <= text.rfind(">"):
            return None
        found = open_value(text)
        if found is None:
            return None
        policy = _policy(values)
        opened, offset = found
        name, attributes, port, typed = opened.groups()
        allowed = policy.values.get(name, {}).get(port)
        if not allowed or typed.startswith("{"):
            return None
        written = ATTRIBUTE.findall(attributes)
        refused = {value for attribute, value in written if attribute != "name" and value in allowed}
        sibling = previous_sibling(text[:offset + opened.start()])
        if sibling is not None:
            parent, sibling_name, sibling_attributes = sibling
            held = policy.held(parent, (sibling_name, sibling_attributes), name).get(port)
            if held in allowed:
                refused |= allowed - {held}
            same_so_far = sibling_attributes[:len(written)] == written
            if parent in policy.scopes and sibling_name == name and same_so_far \
                    and len(sibling_attributes) == len(written) + 1 and sibling_attributes[-1][0] == port:
                refused.add(sibling_attributes[-1][1])
        refused &= allowed
        alternative = previous_alternative(text[:offset + opened.start()])
        if alternative is not None and alternative[0] == name:
            # the earlier start's ports but name: the same values so far, and this port the one left
            earlier, so_far = step_attributes(alternative[1]), step_attributes(written)
            same = all(earlier.get(key) == value for key, value in so_far.items())
            if same and set(earlier) - set(so_far) == {port} and earlier[port] in allowed \
                    and refused | {earlier[port]} != allowed:   # never at the cost of the rules above
                refused.add(earlier[port])
        if not refused or refused == allowed:
            return None  # nothing to refuse, or nothing left to write
        return typed, allowed, frozenset(refused)

    def refused_tag(self, text: str, values) -> tuple[str, frozenset] | None:
        """``(tag so far, the refused tags)`` when ``text`` ends inside an element's tag name (or
        right after its ``<``) and the previous sibling, under a parent of the policy's scopes, is
        a leaf any element of its tag would copy (:attr:`RepeatPolicy.fixed`), or the set-up of a
        step that cannot take the value it holds (:meth:`RepeatPolicy.held`); else None."""
        tail = text[-80:]
        opened = OPEN_TAG.search(tail)
        if opened is None:
            return None
        policy = _policy(values)
        before = text[:len(text) - len(tail) + opened.start()]
        sibling = previous_sibling(before)
        if sibling is None:
            return None
        parent, name, attributes = sibling
        typed = opened.group(1) or ""
        steps = set(policy.setups) | ({name} if policy.holds(name) else set())
        refused = {step for step in steps if step.startswith(typed) and not policy.fits(before, step)}
        if parent in policy.scopes and name.startswith(typed) and _is_copy(policy.fixed, name, attributes):
            refused.add(name)
        return (typed, frozenset(refused)) if refused else None

    def rule(self, text: str, values) -> tuple[str, list[int]] | None:
        """None (no say) or ``("refuse", ids)`` for the token after ``text``."""
        policy = _policy(values)
        tag = self.refused_tag(text, policy)
        if tag is not None:
            typed, names = tag
            kept = [n for n in policy.names if n not in names and n.startswith(typed)]
            return self._refuse(names, typed, kept, _TAG_ENDS, _leads_to_name)
        found = self.refused_values(text, policy)
        if found is None:
            return None
        typed, allowed, refused = found
        kept = [v for v in allowed if v not in refused and v.startswith(typed)]
        return self._refuse(refused, typed, kept, ('"',), _leads_to)

    def _refuse(self, refused, typed: str, kept: list[str], ends, leads_to) -> tuple[str, list[int]] | None:
        """The tokens that go on from ``typed`` toward one of ``refused`` (followed by one of ``ends``)
        and can lead to none of ``kept``."""
        ids: set[int] = set()
        for word in refused:
            if not word.startswith(typed):
                continue
            for end in ends:
                for piece in self.index.texts_toward(word[len(typed):] + end):
                    if not any(leads_to(typed + piece, k) for k in kept):
                        ids.update(self.index.ids(piece))
        return ("refuse", sorted(ids)) if ids else None


#: what can follow a complete tag name
_TAG_ENDS = (" ", "/", ">")
_NAME_CHAR = re.compile(r"[A-Za-z0-9_]*")


def _leads_to(written: str, value: str) -> bool:
    """Can a value whose text so far is ``written`` (perhaps run on past its closing quote) be ``value``?"""
    quote = written.find('"')
    if quote < 0:
        return value.startswith(written)
    return written[:quote] == value


def _leads_to_name(written: str, name: str) -> bool:
    """Can a tag whose text so far is ``written`` (perhaps run on past the name) be ``name``?"""
    end = _NAME_CHAR.match(written).end()
    return name.startswith(written) if end == len(written) else written[:end] == name


def _elements(parent) -> list:
    """An XML element's child elements (not its comments)."""
    return [child for child in parent if isinstance(child.tag, str)]


def find_repeats(text: str, values) -> list[str]:
    """What the guard refuses, found in a finished document ``text``: one line per leaf that repeats
    its previous sibling under a parent of the policy's scopes (its last attribute a world value,
    or its tag fixing every port), per node naming one world value in two ports, per step
    that does not take the value of the set-up right before it, and per alternative that begins
    with the leaf the alternative before it began with (its last attribute a world value;
    :mod:`toolkit.alternatives`) (``values``: a :class:`RepeatPolicy`, or a bare
    :func:`port_values` mapping). Empty for the decoder's trees."""
    from ..tree.xmlsafe import parse_xml

    policy = _policy(values)
    found = []
    document = parse_xml(text)
    # under a sequence, the leaf that ran right before, through sequences (previous_sibling)
    before_of = ran_before(document, lambda e: e.tag, _elements)
    for parent in document.iter():
        children = _elements(parent)
        through = parent.tag in SEQUENCES
        for previous, element in zip([None] + children, children):
            before = before_of.get(id(element), (None, None))[1] if through else previous
            ports = policy.values.get(element.tag, {})
            named = [(k, v) for k, v in element.attrib.items() if k != "name" and v in ports.get(k, ())]
            for i, (port, value) in enumerate(named):
                if any(v == value for _, v in named[:i]):
                    found.append(f"{element.tag} names {value} twice ({port})")
            if through and before is not None:   # ran_before gives leaves only
                wrong = handover(policy.setups, (before.tag, before.attrib), (element.tag, element.attrib))
                if wrong:
                    found.append(wrong)
            if parent.tag not in policy.scopes or before is None or len(before) or len(element) \
                    or before.tag != element.tag:
                continue
            last = list(element.attrib.items())[-1:]
            same = list(before.attrib.items()) == list(element.attrib.items())
            if (same and last and last[0][1] in ports.get(last[0][0], ())) \
                    or _is_copy(policy.fixed, element.tag, list(before.attrib.items())):
                found.append(f"{leaf_text(element.tag, element.attrib)} repeats its previous sibling")
    for parent, leaf in repeated_starts(document, lambda e: e.tag, _elements, lambda e: dict(e.attrib)):
        last = list(step_attributes(leaf.attrib).items())[-1:]
        if last and last[0][1] in policy.values.get(leaf.tag, {}).get(last[0][0], ()):
            found.append(describe(leaf_text(leaf.tag, leaf.attrib), parent.tag))
    return found
