"""From a tree to an operator's description of it.

The describer reads the tree itself (not the pattern that made it), so that it
can describe any tree built from the nodes it knows: our grammar's trees and
the mined corpus trees alike. Each node becomes a phrase: a leaf through the
lexicon (``MoveTo location="shelf_a"`` -> "drive to shelf A"), a control or
decorator through a jinja2 template that combines its children's phrases
(``templates.yaml``). Idioms are recognised: a Fallback whose first child is a
condition is a guard ("if door A is closed, open door A"), a Sequence that
starts with one is a gate, a Parallel beside ``KeepRunningUntilFailure`` over
a condition is a monitor, a ReactiveSequence led by a condition is a check
made on every tick. The main tree's steps are laid out by one of several
layouts (first/then/finally, a numbered list, a request, goal first).

Variation comes from the seeded generator the caller passes: the template of
each node, synonyms of each leaf and value, digits or words for counts, the
layout. A node the describer has no words for raises :class:`Undescribable`.
"""

from __future__ import annotations

import random
from typing import Mapping, Sequence

from ..palette import Palette, RESERVED_ATTRIBUTES
from ..porttypes import blackboard_key, is_blackboard_pointer
from ..tree.model import Document, Node
from .words import WORLD_BOUND, humanize, lexicon, number_forms, preposition, render, seconds, templates, \
    value_forms

#: First words after which an inferred action's name already reads as an imperative.
VERBS = frozenset("""go move compute follow pick place detect find open close wait spin back clear check set get
send publish say speak load save turn rotate drive navigate grasp release approach dock charge look search start
stop reset update initialize init plan execute run read write call take drop push pull lift grab put return scan
track select choose play record capture calculate estimate localize align attach detach home park""".split())
LOOPS = ("LoopString", "LoopInt", "LoopDouble", "LoopBool")
SEQUENCES = ("Sequence", "SequenceWithMemory")
#: First words of a phrase that cannot follow "The robot should" or "Please".
SUBORDINATE = frozenset({"if", "unless", "when", "depending", "at", "for"})


class Undescribable(Exception):
    """The tree uses a node or attribute the describer has no words for."""


class Describer:
    """Describe one document; ``values`` maps world-bound types to the world's names (may be empty)."""

    def __init__(self, document: Document, palette: Palette, lexicon_palette: str | None, rng: random.Random,
                 values: Mapping[str, Sequence[str]] | None = None):
        self.doc = document
        self.palette = palette
        self.rng = rng
        self.entries = lexicon()["palettes"].get(lexicon_palette or "", {})
        self.values = {k: list(v) for k, v in (values or {}).items()}
        self.said: dict[str, str] = {}
        self.nouns: dict[str, str] = {}
        self.routines: set[str] = set()
        #: the object the last Pick described picked up (a later Place or Stack of it may say "it")
        self.holding: str | None = None

    # ------------------------------------------------------------------ choices
    def choose(self, options: Sequence):
        return options[self.rng.randrange(len(options))]

    def template(self, key: str, **variables) -> str:
        return render(self.choose(templates()[key]), **variables)

    def count(self, value: str) -> str:
        forms = number_forms(value)
        words = [f for f in forms if f.isalpha()]
        if words and self.rng.random() < 0.35:
            return words[0]
        return forms[1] if len(forms) > 1 and not forms[1].isalpha() else forms[0]

    def say_value(self, value: str) -> str:
        if value not in self.said:
            self.said[value] = self.choose(value_forms(value))
        return self.said[value]

    def world_type(self, value: str) -> str | None:
        return next((t for t in WORLD_BOUND if value in self.values.get(t, ())), None)

    # ------------------------------------------------------------------ whole document
    def describe(self) -> str:
        main = self.doc.tree(self.doc.main_tree_id() or "")
        if main is None or main.root is None:
            raise Undescribable("no main tree")
        root = main.root
        if root.type_id in SEQUENCES and len(root.children) > 1 and not self.is_condition(root.children[0]):
            steps = [self.phrase(child) for child in root.children]
            last = root.children[-1]
        else:
            steps = [self.phrase(root)]
            last = root
        body = render(self.choose(self.layouts(steps)), steps=steps)
        goal = self.goal(last)
        if goal and self.rng.random() < 0.3:
            lower = body if body.startswith("I ") else body[:1].lower() + body[1:]
            return render(self.choose(templates()["goal_layout"]), goal=goal, body=body, body_lower=lower)
        return body

    def layouts(self, steps: list[str]) -> list[str]:
        """The layouts that read well for these steps: lists only for short plain steps, requests for verbs."""
        options = list(templates()["layout"])
        if len(steps) <= 4 and not any("," in s or ";" in s for s in steps):
            options += templates()["layout_simple"]
        if not any(s.split(" ", 1)[0] in SUBORDINATE for s in steps):
            options += templates()["layout_request"]
        return options

    def goal(self, node: Node) -> str | None:
        goals = templates()["goals"]
        attrs = node.attributes
        literal = {k: v for k, v in attrs.items() if not is_blackboard_pointer(v)}
        if node.type_id == "MoveTo" and "location" in literal:
            return render(self.choose(goals["at"]), place=self.say_value(literal["location"]))
        if node.type_id == "GoToDock":
            return render(self.choose(goals["at"]), place=self.say_value("dock"))
        if node.type_id == "Charge":
            return render(self.choose(goals["charged"]))
        if node.type_id == "Place" and "object" in literal and "target" in literal:
            return render(self.choose(goals["in"]), object=self.say_value(literal["object"]),
                          target=self.say_value(literal["target"]), into=preposition(literal["target"]))
        if node.type_id == "Stack" and "object" in literal and "on" in literal:
            return render(self.choose(goals["stack"]), object=self.say_value(literal["object"]),
                          on=self.say_value(literal["on"]))
        return None

    # ------------------------------------------------------------------ conditions
    def model(self, node: Node):
        return self.palette.get(node.type_id or "")

    def is_condition(self, node: Node) -> bool:
        if node.is_subtree or self.special(node):
            return False
        if node.type_id == "Inverter" and len(node.children) == 1:
            return self.is_condition(node.children[0])
        model = self.model(node)
        return model is not None and model.kind == "condition" and not node.children

    def condition(self, node: Node) -> tuple[str, str]:
        """(positive, negative) statements of a condition-like node."""
        if node.type_id == "Inverter":
            positive, negative = self.condition(node.children[0])
            return negative, positive
        entry = self.entries.get(node.type_id)
        if entry and "pos" in entry:
            variables = self.port_variables(node)
            return render(self.choose(entry["pos"]), **variables), render(self.choose(entry["neg"]), **variables)
        words = humanize(node.type_id) + self.literal_suffix(node)
        return (self.choose([f'"{words}" holds', f"the {words} check passes"]),
                self.choose([f'"{words}" does not hold', f"the {words} check fails"]))

    # ------------------------------------------------------------------ leaves
    def port_variables(self, node: Node) -> dict:
        model = self.model(node)
        variables: dict[str, str | None] = {}
        ports = model.ports if model is not None else {}
        for name, port in ports.items():
            value = node.attributes.get(name)
            if value is None or port.direction == "output":
                variables[name] = None
            elif is_blackboard_pointer(value):
                key = blackboard_key(value) or value
                variables[name] = self.nouns.get(key) or f"the {humanize(key)}"
            elif port.type in WORLD_BOUND:
                variables[name] = self.say_value(value)
            else:
                variables[name] = value
        held = node.attributes.get("object")
        if node.type_id in ("Place", "Stack") and held and held == self.holding and self.rng.random() < 0.7:
            variables["object"] = "it"
        self.holding = held if node.type_id == "Pick" else None
        target = node.attributes.get("target")
        variables["into"] = preposition(target) if target and not is_blackboard_pointer(target) else "in"
        return variables

    def literal_suffix(self, node: Node) -> str:
        literals = [(k, v) for k, v in node.port_attributes().items() if not is_blackboard_pointer(v)]
        if not literals:
            return ""
        return " with " + " and ".join(f'{humanize(k)} "{v}"' for k, v in literals)

    def leaf(self, node: Node) -> str:
        entry = self.entries.get(node.type_id)
        if entry and "phrases" in entry:
            variables = self.port_variables(node)
            text = render(self.choose(entry["phrases"]), **variables)
            for port, nouns in (entry.get("outputs") or {}).items():
                key = blackboard_key(node.attributes.get(port, "") or "")
                if key and key not in self.nouns:
                    self.nouns[key] = render(self.choose(nouns), **variables)
            return text
        words = humanize(node.type_id)
        suffix = self.literal_suffix(node)
        if words.split(" ")[0].lower() in VERBS:
            return words + suffix
        return self.choose([f'run "{words}"', f'perform the "{words}" step', f'do "{words}"']) + suffix

    # ------------------------------------------------------------------ dispatch
    def special(self, node: Node) -> bool:
        return any(k in RESERVED_ATTRIBUTES and k not in ("name", "ID") for k in node.attributes)

    def phrase(self, node: Node) -> str:
        if self.special(node) and not node.is_subtree:
            raise Undescribable(f"{node.label} carries a pre- or post-condition")
        if node.is_subtree:
            return self.subtree(node)
        if self.is_condition(node):
            return self.template("check", cond=self.condition(node)[0])
        type_id = node.type_id or ""
        model = self.model(node)
        if model is None:
            raise Undescribable(f"unknown node {type_id}")
        if not node.children and model.kind in ("action", "condition"):
            return self.leaf(node)
        handler = getattr(self, "node_" + type_id, None)
        if handler is None:
            raise Undescribable(f"no words for {type_id}")
        return handler(node)

    def kids(self, node: Node) -> list[str]:
        return [self.phrase(c) for c in node.children]

    def attribute(self, node: Node, name: str) -> str:
        value = node.attributes.get(name)
        if value is None:
            model = self.model(node)
            port = model.ports.get(name) if model is not None else None
            value = port.default if port is not None else None
        if value is None or is_blackboard_pointer(value):
            raise Undescribable(f"{node.label}.{name} is not a literal")
        return value

    # ------------------------------------------------------------------ controls
    def node_Sequence(self, node: Node) -> str:
        children = node.children
        if len(children) == 1:
            return self.phrase(children[0])
        if self.is_condition(children[0]) and not self.is_condition(children[1]):
            rest = children[1:]
            phrase = self.phrase(rest[0]) if len(rest) == 1 else self.template("sequence", kids=self.kids(
                Node("Sequence", children=rest)))
            return self.template("gated", cond=self.condition(children[0])[0], rest=phrase)
        return self.template("sequence", kids=self.kids(node))

    node_SequenceWithMemory = node_Sequence

    def node_Fallback(self, node: Node) -> str:
        children = node.children
        if len(children) == 1:
            return self.phrase(children[0])
        if self.is_condition(children[0]):
            positive, negative = self.condition(children[0])
            rest = children[1:]
            if len(rest) == 1:
                phrase = self.phrase(rest[0])
            else:
                kids = [self.phrase(c) for c in rest]
                phrase = self.template("fallback", a=kids[0], others=kids[1:])
            key = "guard_inverted" if children[0].type_id == "Inverter" else "guard"
            return self.template(key, cond=positive, neg=negative, rest=phrase)
        kids = self.kids(node)
        return self.template("fallback", a=kids[0], others=kids[1:])

    def node_ReactiveSequence(self, node: Node) -> str:
        children = node.children
        leading = []
        for child in children[:-1]:
            if not self.is_condition(child):
                break
            leading.append(child)
        if leading:
            rest = children[len(leading):]
            phrase = self.phrase(rest[0]) if len(rest) == 1 else self.template(
                "sequence", kids=[self.phrase(c) for c in rest])
            cond = " and ".join(self.condition(c)[0] for c in leading)
            return self.template("reactive_guard", cond=cond, rest=phrase)
        if len(children) == 1:
            return self.phrase(children[0])
        return self.template("reactive_sequence", kids=self.kids(node))

    def node_ReactiveFallback(self, node: Node) -> str:
        children = node.children
        if len(children) == 2 and self.is_condition(children[0]):
            return self.template("reactive_until", cond=self.condition(children[0])[0],
                                 rest=self.phrase(children[1]))
        if len(children) == 1:
            return self.phrase(children[0])
        kids = self.kids(node)
        return self.template("reactive_fallback", a=kids[0], others=kids[1:])

    def node_Parallel(self, node: Node) -> str:
        children = node.children
        if (len(children) == 2 and children[1].type_id == "KeepRunningUntilFailure" and
                self.is_condition(children[1].children[0])):
            return self.template("monitor", a=self.phrase(children[0]),
                                 cond=self.condition(children[1].children[0])[0])
        success = int(self.attribute(node, "success_count"))
        if success < 0:
            success = len(children) + success + 1
        if success >= len(children):
            until = ", until all of them have succeeded"
        elif success == 1:
            until = ", finishing as soon as one of them succeeds"
        else:
            until = f", until {success} of them have succeeded"
        return self.template("parallel", kids=self.kids(node), until=until)

    def node_ParallelAll(self, node: Node) -> str:
        return self.template("parallel", kids=self.kids(node), until=", waiting for all of them to finish")

    def node_IfThenElse(self, node: Node) -> str:
        children = node.children
        if not self.is_condition(children[0]):
            raise Undescribable("IfThenElse without a condition first")
        cond = self.condition(children[0])[0]
        if len(children) == 3:
            return self.template("if_else", cond=cond, b=self.phrase(children[1]), c=self.phrase(children[2]))
        return self.template("if_only", cond=cond, b=self.phrase(children[1]))

    def node_RecoveryNode(self, node: Node) -> str:
        a, b = self.kids(node)
        retries = self.attribute(node, "number_of_retries")
        return self.template("recovery", a=a, b=b, n=self.count(retries), one=retries.strip() == "1")

    def node_RoundRobin(self, node: Node) -> str:
        return self.template("round_robin", kids=self.kids(node))

    def node_PipelineSequence(self, node: Node) -> str:
        if len(node.children) == 1:
            return self.phrase(node.children[0])
        return self.template("pipeline", kids=self.kids(node))

    # ------------------------------------------------------------------ decorators
    def node_RetryUntilSuccessful(self, node: Node) -> str:
        attempts = self.attribute(node, "num_attempts")
        a = self.phrase(node.children[0])
        if int(attempts) < 0:
            return self.template("retry_forever", a=a)
        return self.template("retry", a=a, n=self.count(attempts))

    def node_Repeat(self, node: Node) -> str:
        cycles = self.attribute(node, "num_cycles")
        a = self.phrase(node.children[0])
        if int(cycles) < 0:
            return self.template("repeat_forever", a=a)
        return self.template("repeat", a=a, n=self.count(cycles))

    def node_Timeout(self, node: Node) -> str:
        return self.template("timeout", a=self.phrase(node.children[0]), secs=seconds(self.attribute(node, "msec")))

    def node_Delay(self, node: Node) -> str:
        return self.template("delay", a=self.phrase(node.children[0]),
                             secs=seconds(self.attribute(node, "delay_msec")))

    def node_ForceSuccess(self, node: Node) -> str:
        return self.template("force_success", a=self.phrase(node.children[0]))

    def node_ForceFailure(self, node: Node) -> str:
        return self.template("force_failure", a=self.phrase(node.children[0]))

    def node_Inverter(self, node: Node) -> str:
        return self.template("invert", a=self.phrase(node.children[0]))

    def node_KeepRunningUntilFailure(self, node: Node) -> str:
        return self.template("keep_running", a=self.phrase(node.children[0]))

    def node_RateController(self, node: Node) -> str:
        return self.template("rate", a=self.phrase(node.children[0]), hz=self.attribute(node, "hz"))

    def node_DistanceController(self, node: Node) -> str:
        return self.template("distance", a=self.phrase(node.children[0]), d=self.attribute(node, "distance"))

    def node_SingleTrigger(self, node: Node) -> str:
        return self.template("single", a=self.phrase(node.children[0]))

    def loop(self, node: Node) -> str:
        queue = self.attribute(node, "queue")
        items = [item for item in queue.split(";") if item]
        if not items:
            raise Undescribable("empty loop queue")
        said = [self.say_value(item) if self.world_type(item) else item for item in items]
        listed = said[0] if len(said) == 1 else ", ".join(said[:-1]) + " and " + said[-1]
        key = blackboard_key(node.attributes.get("value", "") or "")
        item_type = self.world_type(items[0]) or "default"
        nouns = lexicon()["loop_item"]
        outer = self.nouns.get(key) if key else None
        if key:
            self.nouns[key] = self.choose(nouns.get(item_type, nouns["default"]))
        a = self.phrase(node.children[0])
        if key:
            if outer is None:
                self.nouns.pop(key, None)
            else:
                self.nouns[key] = outer
        return self.template("loop", items=listed, a=a)

    node_LoopString = node_LoopInt = node_LoopDouble = node_LoopBool = loop

    # ------------------------------------------------------------------ leaves that are built-ins
    def node_Sleep(self, node: Node) -> str:
        return self.template("sleep", secs=seconds(self.attribute(node, "msec")))

    def node_AlwaysSuccess(self, node: Node) -> str:
        return self.template("always_success")

    def node_AlwaysFailure(self, node: Node) -> str:
        return self.template("always_failure")

    def node_SetBlackboard(self, node: Node) -> str:
        return self.template("set_blackboard", key=node.attributes.get("output_key", ""),
                             value=node.attributes.get("value", ""))

    def node_Script(self, node: Node) -> str:
        return self.template("script", code=self.attribute(node, "code"))

    # ------------------------------------------------------------------ subtrees
    def subtree(self, node: Node) -> str:
        tree_id = node.type_id or ""
        tree = self.doc.tree(tree_id)
        if tree is None or tree.root is None:
            raise Undescribable(f"SubTree {tree_id} is not defined here")
        saved = dict(self.nouns)
        inner: dict[str, str] = {}
        if node.attributes.get("_autoremap") == "true":
            inner.update(saved)
        for port, value in node.attributes.items():
            if port in RESERVED_ATTRIBUTES:
                continue
            if is_blackboard_pointer(value):
                key = blackboard_key(value) or value
                inner[port] = saved.get(key) or f"the {humanize(key)}"
            else:
                inner[port] = self.say_value(value) if self.world_type(value) else f'"{value}"'
        self.nouns = inner
        try:
            body = self.phrase(tree.root)
        finally:
            self.nouns = saved
        name = humanize(tree_id)
        if tree_id in self.routines:
            return self.template("subtree_again", a=body, name=name)
        self.routines.add(tree_id)
        return self.template("subtree_first", a=body, name=name)


def describe(document: Document, palette: Palette, rng: random.Random, lexicon_palette: str | None = None,
             values: Mapping[str, Sequence[str]] | None = None) -> str:
    """A description of ``document`` (raises :class:`Undescribable`)."""
    return Describer(document, palette, lexicon_palette, rng, values).describe()
