"""The palette a tree (or a corpus of trees) implies.

:func:`infer_palette` lists every node type the documents use that is neither a
BehaviorTree.CPP 4.10 built-in (:data:`toolkit.builtins.BUILTINS`) nor a
SubTree, with the ports it is used with. It is how a mined tree that ships no
palette can still be validated: the palette says what the robot must offer for
the tree to load.

Rules, in order of preference:

1. A ``<TreeNodesModel>`` entry (:attr:`Document.models`) is the palette's
   model as it is: its kind, its ports with their types and directions. When
   several documents model the same node, the first one wins.
2. Otherwise the kind comes from the explicit tag (``<Action ID=...>``,
   ``<Condition>``, ``<Control>``, ``<Decorator>``; the most frequent tag when
   the uses disagree, ties broken in the order action, condition, control,
   decorator); else from the number of children: a type ever used with two or
   more children is a control, else one used with exactly one child is a
   decorator, else it is a leaf. A leaf is a condition only when its name says
   so (a deliberately conservative rule): it starts with ``Is``, ``Has``,
   ``Can``, ``Are`` or ``Check`` followed by an upper-case letter, a digit or
   ``_`` (``IsStuck``, ``Check_battery``; not ``Isolate`` or ``Checkout``), or
   with ``is_``, ``has_``, ``can_``, ``are_``, ``check_``; or it ends with
   ``Condition``, ``Reached``, ``Available`` or ``Valid`` (``GoalReached``),
   with something before the suffix. Every other leaf is an action.
3. Ports are the union of the attribute names the type is used with, except
   reserved attributes (``name``, ``ID``, ``_autoremap``, pre- and
   post-conditions) and names BT.CPP 4.10 does not accept as port names
   (:func:`toolkit.palette.port_name_problem`). They are untyped (``any``) and
   never required. A port whose every value is a ``{key}`` pointer is
   ``inout`` (it may be read or written: nothing in the XML tells which); one
   given a literal at least once is ``input`` (a literal cannot be written to).
4. Children follow BT.CPP: controls 1 or more, decorators exactly 1, leaves none.

Not inferred: v3 names (``SequenceStar``, ``SubTreePlus``...: migrate first)
and the v3 built-ins v4 removed (``BlackboardCheckInt``...: they are BT.CPP's
own nodes, not the robot's, so a v4 tree using them is reported as unknown),
type names BT.CPP refuses (:func:`toolkit.palette.name_problem`), and the
reserved names (``SubTree``, ``BehaviorTree``, ``root``...).

Nodes are sorted by name and ports by name, so the same documents give the
same palette.
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, field
from typing import Iterable

from .builtins import BUILTINS, RESERVED_NAMES, V3_RENAMES
from .migrate import V3_REMOVED
from .palette import KINDS, TAG_KINDS, NodeModel, Palette, PortModel, default_children, name_problem, \
    port_name_problem
from .porttypes import is_blackboard_pointer
from .tree.model import Document

_CONDITION_RE = re.compile(
    r"(?:(?:Is|Has|Can|Are|Check)[A-Z0-9_]|(?:is|has|can|are|check)_).*"
    r"|.+(?:Condition|Reached|Available|Valid)")

#: Names never inferred as robot nodes.
NOT_INFERRED = frozenset(V3_RENAMES) | frozenset(V3_REMOVED) | RESERVED_NAMES


def looks_like_condition(name: str) -> bool:
    """The conservative naming rule that makes a childless node a condition."""
    return bool(_CONDITION_RE.fullmatch(name))


@dataclass
class _Usage:
    tags: Counter = field(default_factory=Counter)
    child_counts: set = field(default_factory=set)
    #: port name -> True while every value seen was a {pointer}
    ports: dict = field(default_factory=dict)
    line: int | None = None
    source: str | None = None


def _kind(name: str, usage: _Usage) -> str:
    if usage.tags:
        best = max(usage.tags.values())
        return next(kind for kind in KINDS if usage.tags.get(kind) == best)
    if any(count >= 2 for count in usage.child_counts):
        return "control"
    if 1 in usage.child_counts:
        return "decorator"
    return "condition" if looks_like_condition(name) else "action"


def infer_palette(documents: Iterable[Document], name: str = "inferred") -> Palette:
    """The custom nodes the documents use, as a palette (see the module notes for the rules)."""
    models: dict[str, NodeModel] = {}
    usages: dict[str, _Usage] = {}
    for doc in documents:
        for model_name, model in doc.models.items():
            if model.kind == "subtree" or model_name in models or not _inferable(model_name):
                continue
            low, high = default_children(model.kind)
            models[model_name] = NodeModel(model.name, model.kind, dict(sorted(model.ports.items())),
                                           model.description, low, high, False, model.line,
                                           model.source or doc.source)
        for node, _path in doc.walk():
            if node.is_subtree:
                continue
            type_id = node.type_id
            if not type_id or not _inferable(type_id):
                continue
            if node.tag in ("Action", "Condition", "Control", "Decorator") and "ID" not in node.attributes:
                continue
            usage = usages.get(type_id)
            if usage is None:
                usage = usages[type_id] = _Usage(line=node.line, source=doc.source)
            if node.is_explicit:
                usage.tags[TAG_KINDS[node.tag]] += 1
            usage.child_counts.add(len(node.children))
            for key, value in node.port_attributes().items():
                if port_name_problem(key):
                    continue
                usage.ports[key] = usage.ports.get(key, True) and is_blackboard_pointer(value)
    nodes: dict[str, NodeModel] = dict(models)
    for type_id, usage in usages.items():
        if type_id in nodes:
            continue
        kind = _kind(type_id, usage)
        low, high = default_children(kind)
        ports = {port: PortModel(port, "inout" if always_pointer else "input", "any")
                 for port, always_pointer in sorted(usage.ports.items())}
        nodes[type_id] = NodeModel(type_id, kind, ports, "", low, high, False, usage.line, usage.source)
    return Palette(name, dict(sorted(nodes.items())), "inferred from the trees that use these nodes")


def _inferable(type_id: str) -> bool:
    return (type_id not in BUILTINS.nodes and type_id not in NOT_INFERRED and name_problem(type_id) is None)
