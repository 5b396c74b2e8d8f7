"""Compile a request's action list into an EBNF grammar for BT.CPP v4 trees in compact form.

Every string the grammar accepts is a tree the validator accepts for the same action list
(``validate_text(text, palette, actions=offered names)``): that is what makes XML syntax and
action coherency 100% by construction. The grammar allows

* the document frame ``<root BTCPP_format="4"><BehaviorTree ID="MainTree"> ... </BehaviorTree></root>``
  (``ID="Repair"`` for a repair request) holding exactly one node;
* the offered actions and conditions as leaves ``<Name port="value" .../>``, their ports in the
  request's order, every required input port present, output ports bound to ``{key}``;
* BT.CPP's built-in controls and decorators that the prompt names (:data:`CONTROLS`,
  :data:`DECORATORS`) with their required ports, plus ``AlwaysSuccess`` / ``AlwaysFailure``;
  offered nodes of kind control or decorator are nodes with children too, as many as their
  palette's rule allows (``child_rules``, from :func:`child_rules_for`; without one, 1 to
  :attr:`GrammarLimits.max_children` for a control and one for a decorator);
* port values by type: the port's ``values`` (known locations, objects, enum members) or a
  ``{key}`` pointer; integers, numbers and booleans as literals BT.CPP converts; other strings
  as short text without ``" < > & { }``;
* an optional ``name="..."`` on every node (unless ``names=False``: a small model puts a place
  there, ``<GoToDock name="shelf_d"/>``, as if it said where to go), and optional line breaks and
  indentation between elements.

Depth (nodes below ``<BehaviorTree>``), children per node and the length of free text are
bounded (:class:`GrammarLimits`), so the language is finite. The decoder guarantees a closed
document even when the token budget runs out first (:func:`closing_suffix`).
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ..porttypes import NODE_STATUS_VALUES

#: built-in controls the grammar offers: (name, min children, max children or None for the limit).
#: A fallback needs two: with one child it is that child, so a model that closes a fallback after
#: its first child (a guard with no alternative, the trip after it dropped) has lost a branch.
CONTROLS = (("Sequence", 1, None), ("Fallback", 2, None), ("ReactiveSequence", 1, None),
            ("ReactiveFallback", 2, None), ("Parallel", 1, None), ("IfThenElse", 2, 3))
#: built-in decorators: name -> required ports (name, type)
DECORATORS = {"Inverter": (), "ForceSuccess": (), "ForceFailure": (), "KeepRunningUntilFailure": (),
              "RetryUntilSuccessful": (("num_attempts", "int"),), "Repeat": (("num_cycles", "int"),),
              "Timeout": (("msec", "unsigned"),)}
#: built-in leaves (also what :func:`closing_suffix` puts into an empty control)
LEAVES = ("AlwaysSuccess", "AlwaysFailure")
FILLER = "AlwaysFailure"
#: the optional Parallel thresholds: values valid for any number of children >= 1
PARALLEL_VALUES = ("-1", "1")


@dataclass(frozen=True)
class GrammarLimits:
    max_depth: int = 6
    max_children: int = 8
    max_text: int = 40
    max_indent: int = 24


def _lit(text: str) -> str:
    """An EBNF string literal."""
    return json.dumps(text, ensure_ascii=False)


class _Builder:
    def __init__(self, limits: GrammarLimits, names: bool = True):
        self.limits = limits
        self.rules: dict[str, str] = {}
        #: what an element's optional name attribute adds to its attributes' rule
        self.name = "name_attr?" if names else ""

    def add(self, name: str, body: str) -> str:
        self.rules.setdefault(name, body)
        return name

    def value_rule(self, port) -> str:
        """The rule for a port's quoted value (without the quotes)."""
        direction = getattr(port, "direction", "input")
        if direction == "output":
            return "pointer"
        values = list(getattr(port, "values", None) or [])
        type_name = getattr(port, "type", "string")
        if values:
            safe = [v for v in values if v and not set(v) & set('"<>&')]
            if safe:
                body = " | ".join(_lit(v) for v in safe) + " | pointer"
                for name, existing in self.rules.items():
                    if name.startswith("values_") and existing == body:
                        return name
                return self.add(f"values_{sum(n.startswith('values_') for n in self.rules)}", body)
        if type_name == "int":
            return "int_value"
        if type_name == "unsigned":
            return "unsigned_value"
        if type_name == "double":
            return "double_value"
        if type_name == "bool":
            return "bool_value"
        if type_name == "NodeStatus":
            return "status_value"
        return "text_value"

    def attributes(self, ports, together: Sequence[Mapping[str, str]] = ()) -> str:
        """The rule text for an element's attributes in ``ports``' order; ``together``: the only
        combinations some ports may take, each ``{port: literal}`` (one alternative per combination)."""
        combos = [c for c in together if c and all(v and not set(v) & set('"<>&') for v in c.values())]
        if combos:
            return "(" + " | ".join(f"({self._attributes(ports, combo)})" for combo in combos) + ")"
        return self._attributes(ports, {})

    def _attributes(self, ports, fixed: Mapping[str, str]) -> str:
        parts = []
        names = {p.name for p in ports}
        for port in ports:
            if port.name in fixed:
                parts.append(_lit(f' {port.name}="{fixed[port.name]}"'))
                continue
            value = self.value_rule(port)
            attr = f"{_lit(' ' + port.name + '=' + chr(34))} {value} {_lit(chr(34))}"
            required = port.required and port.default is None and getattr(port, "direction", "input") != "output"
            parts.append(attr if required else f"({attr})?")
        if "name" not in names and self.name:  # a port called name would clash with the node's name attribute
            parts.append(self.name)
        return " ".join(parts)


def child_rules_for(actions, palette=None) -> dict[str, tuple[int, int | None]]:
    """``name -> (min, max or None)`` children for the offered controls and decorators: from
    ``palette`` when given, else from the first shipped palette that has a node of that name and kind."""
    rules = {}
    for action in actions:
        if action.kind not in ("control", "decorator"):
            continue
        model = node_model_for(action, palette)
        if model is not None:
            rules[action.name] = (model.min_children, model.max_children)
    return rules


def node_model_for(action, palette=None):
    """The palette node of an offered action: ``palette``'s when given and it has one, else the
    first shipped palette's node of that name and kind; None when there is none."""
    model = palette.get(action.name) if palette is not None else None
    if model is None:
        model = next((m for m in _shipped_models(action.name) if m.kind == action.kind), None)
    return model


def _shipped_models(name: str) -> list:
    from ..palette import find_palette, shipped_palettes

    global _SHIPPED
    if _SHIPPED is None:
        _SHIPPED = [find_palette(p) for p in shipped_palettes()]
    return [m for m in (p.nodes.get(name) for p in _SHIPPED) if m is not None]


_SHIPPED = None


def _default_rule(kind: str, limits: GrammarLimits) -> tuple[int, int]:
    return (1, 1) if kind == "decorator" else (1, limits.max_children)


def _stated_rule(b: _Builder, port: str, literals) -> str | None:
    """The rule for a built-in port that may take only ``literals`` (None when there are none)."""
    safe = [v for v in literals or () if v and not set(v) & set('"<>&{}')]
    return b.add(f"stated_{port}", " | ".join(_lit(v) for v in safe)) if safe else None


def compile_ebnf(actions, repair: bool = False, limits: GrammarLimits | None = None,
                 child_rules: dict | None = None, names: bool = True, without: frozenset = frozenset(),
                 stated: Mapping[str, Sequence[str]] | None = None,
                 together: Mapping[str, Sequence[Mapping[str, str]]] | None = None) -> str:
    """The EBNF text (xgrammar's dialect) for a request's ``actions`` (:class:`ActionSpec` list);
    ``names``: nodes may carry a ``name`` attribute; ``without``: built-in controls and decorators
    not to offer (a repair of a leaf whose retries ran out gets no ``RetryUntilSuccessful``);
    ``stated``: built-in decorator port -> the only literals it may take (``Timeout``'s ``msec``
    from the durations a description states, :func:`toolkit.generators.quantities.builtin_stated`);
    ``together``: action name -> the only combinations of port values its element may carry
    (``Stack``'s stated (object, on) pairs, :func:`toolkit.generators.stacks.grounded_stacks`)."""
    limits = limits or GrammarLimits()
    child_rules = child_rules or {}
    b = _Builder(limits, names)
    tree_id = "Repair" if repair else "MainTree"
    b.add("root", f'{_lit(chr(60) + "root BTCPP_format=" + chr(34) + "4" + chr(34) + ">")} ws '
                  f'{_lit("<BehaviorTree ID=" + chr(34) + tree_id + chr(34) + ">")} ws node1 ws '
                  f'{_lit("</BehaviorTree>")} ws {_lit("</root>")}')
    b.add("ws", f'("\\n" [ ]{{0,{limits.max_indent}}})?')
    b.add("pointer", '"{" [A-Za-z_] [A-Za-z0-9_]{0,31} "}"')
    b.add("int_value", '"-1" | "0" | [1-9] [0-9]{0,5}')
    b.add("unsigned_value", '"0" | [1-9] [0-9]{0,6}')
    b.add("double_value", '"-"? ("0" | [1-9] [0-9]{0,5}) ("." [0-9]{1,4})?')
    b.add("bool_value", '"true" | "false"')
    b.add("status_value", " | ".join(_lit(v) for v in NODE_STATUS_VALUES if v != "IDLE"))
    # free text: no quote, markup or braces, and no control character (XML 1.0 forbids most of them,
    # and a tab or line break in an attribute comes back as a space)
    b.add("text_value", f'[^"<>&{{}}\\x00-\\x1f\\x7f]{{1,{limits.max_text}}} | pointer')
    if names:
        b.add("name_attr", f'" name=\\"" [A-Za-z0-9_] [A-Za-z0-9_ -]{{0,{limits.max_text - 1}}} "\\""')

    leaves, parents = [], []  # parents: (name, attrs rule text, min, max)
    for name in LEAVES:
        leaves.append(b.add(f"leaf_{len(leaves)}", f'{_lit("<" + name)} {b.name} "/>"'))
    seen = set(LEAVES)
    for action in actions:
        if action.name in seen:
            continue
        seen.add(action.name)
        attrs = b.attributes(action.ports, (together or {}).get(action.name, ()))
        if action.kind in ("control", "decorator"):
            low, high = child_rules.get(action.name) or _default_rule(action.kind, limits)
            high = max(low, limits.max_children) if high is None else high
            parents.append((action.name, attrs, low, high))
        else:
            leaves.append(b.add(f"leaf_{len(leaves)}", f'{_lit("<" + action.name)} {attrs} "/>"'))
    for name, low, high in CONTROLS:
        if name in seen or name in without:
            continue
        attrs = b.name
        if name == "Parallel":
            threshold = " | ".join(_lit(v) for v in PARALLEL_VALUES)
            attrs = (f'(" success_count=\\"" ({threshold}) "\\"")? (" failure_count=\\"" ({threshold}) "\\"")? '
                     + b.name)
        parents.append((name, attrs, low, high or limits.max_children))
    for name, ports in DECORATORS.items():
        if name in seen or name in without:
            continue
        attrs = " ".join(f'" {p}=\\"" {_stated_rule(b, p, (stated or {}).get(p)) or t + "_value"} "\\""'
                         for p, t in ports)
        parents.append((name, (attrs + " " + b.name).strip(), 1, 1))

    depth = limits.max_depth
    b.add("leaf", " | ".join(leaves))
    for level in range(1, depth + 1):
        if level == depth:
            b.add(f"node{level}", "leaf")
            continue
        alternatives = ["leaf"]
        for name, attrs, low, high in parents:
            child = f"node{level + 1}"
            if low == high == 1:
                children = f"ws {child} ws"
            else:
                extra = high - low
                children = " ".join([f"ws {child}"] * low) + (f" (ws {child}){{0,{extra}}}" if extra else "") + " ws"
            rule = f"p{level}_{len(alternatives)}"
            b.add(rule, f'{_lit("<" + name)} {attrs} ">" {children} {_lit("</" + name + ">")}')
            alternatives.append(rule)
        b.add(f"node{level}", " | ".join(alternatives))
    return "\n".join(f"{name} ::= {body}" for name, body in b.rules.items()) + "\n"


# --------------------------------------------------------------------------- closing guarantee
_TAG = re.compile(r"<(/?)([A-Za-z_][A-Za-z0-9_]*)((?:\s+[^\s=<>/]+=\"[^\"]*\")*)\s*(/?)>")


def open_elements(text: str) -> list[list]:
    """The elements still open at the end of ``text``: ``[name, children so far]``, outermost first."""
    stack: list[list] = []
    for match in _TAG.finditer(text):
        closing, name, _, empty = match.groups()
        if closing:
            if stack and stack[-1][0] == name:
                stack.pop()
            continue
        if stack:
            stack[-1][1] += 1
        if not empty:
            stack.append([name, 0])
    return stack


def minimum_children(name: str, actions=(), child_rules: dict | None = None) -> int:
    """How many children the element ``name`` needs (0 for the document frame)."""
    if child_rules and name in child_rules:
        return child_rules[name][0]
    if name in ("root",):
        return 0
    if name == "BehaviorTree":
        return 1
    for control, low, _ in CONTROLS:
        if control == name:
            return low
    if name in DECORATORS:
        return 1
    for action in actions:
        if action.name == name and action.kind in ("control", "decorator"):
            return 1
    return 0


def between_elements(text: str) -> bool:
    """True when ``text`` ends after a complete tag (only whitespace may follow its ``>``)."""
    stripped = text.rstrip(" \n")
    return stripped.endswith(">") and stripped.rfind("<") < stripped.rfind(">")


def closing_suffix(text: str, actions=(), tree_id: str = "MainTree", child_rules: dict | None = None) -> str:
    """The shortest text closing every open element of ``text`` (which must end between elements),
    adding :data:`FILLER` leaves where a control or decorator still lacks a child (and the
    ``<BehaviorTree ID=tree_id>`` itself when the text stops right after ``<root>``)."""
    stack = open_elements(text)
    out = []
    if [name for name, _ in stack] == ["root"] and stack[0][1] == 0:
        stack.append(["BehaviorTree", 0])
        out.append(f'<BehaviorTree ID="{tree_id}">')
    for name, count in reversed(stack):
        missing = minimum_children(name, actions, child_rules) - count
        out.extend([f"<{FILLER}/>"] * max(missing, 0))
        out.append(f"</{name}>")
    return "".join(out)
