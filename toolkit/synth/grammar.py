"""A grammar of tree patterns, sampled over a palette with controlled size and depth.

A sampler draws a task as a few *steps* (each a pattern: a waypoint sequence,
a guarded door passage, a fallback between routes, a retried pick, a
RecoveryNode with recovery actions, a reactive battery check, a parallel
monitor, a loop over a queue of places, a timeout...), puts them in a
Sequence, sometimes wraps the whole task (retry it, repeat it, abort it when a
condition fails) and sometimes turns a parameterised step into a SubTree
called several times with remapped ports. :class:`NavSampler` and
:class:`TabletopSampler` work over our palettes with a world's values;
:class:`InferredSampler` over a palette inferred from a mined tree, with the
attribute sets that tree used for each node.

Every draw goes through the one ``random.Random`` the caller passes, so a seed
gives the same trees. :meth:`Sampler.document` retries until the tree fits
``max_nodes`` and ``max_depth``.
"""

from __future__ import annotations

import random
from typing import Callable, Mapping, Sequence

from ..tree.model import Document, Node, TreeDef

MAIN = "MainTree"


def node(tag: str, *children: Node, **attributes: str) -> Node:
    return Node(tag, {k: str(v) for k, v in attributes.items()}, list(children))


def seq(*children: Node) -> Node:
    return children[0] if len(children) == 1 else node("Sequence", *children)


def size(n: Node) -> int:
    return 1 + sum(size(c) for c in n.children)


def depth(n: Node) -> int:
    return 1 + max((depth(c) for c in n.children), default=0)


def document_size(doc: Document) -> int:
    return sum(size(t.root) for t in doc.trees if t.root is not None)


def document_depth(doc: Document) -> int:
    """Depth of the main tree with SubTrees expanded."""
    def expanded(n: Node, seen: frozenset) -> int:
        if n.is_subtree:
            tree = doc.tree(n.type_id or "")
            if tree is None or tree.root is None or n.type_id in seen:
                return 1
            return 1 + expanded(tree.root, seen | {n.type_id})
        return 1 + max((expanded(c, seen) for c in n.children), default=0)

    main = doc.tree(doc.main_tree_id() or "")
    return expanded(main.root, frozenset({main.id})) if main is not None and main.root is not None else 0


class Sampler:
    """Base: steps weighted by :meth:`steps`, composed into a document."""

    name = "sampler"

    def __init__(self, rng: random.Random, max_nodes: int = 28, max_depth: int = 7):
        self.rng = rng
        self.max_nodes = max_nodes
        self.max_depth = max_depth

    # -- helpers ------------------------------------------------------------------
    def pick(self, options: Sequence):
        return options[self.rng.randrange(len(options))]

    def sample(self, options: Sequence, k: int) -> list:
        return self.rng.sample(list(options), k)

    def chance(self, p: float) -> bool:
        return self.rng.random() < p

    def weighted(self, table: Sequence[tuple[float, Callable[[], Node]]]) -> Node:
        total = sum(w for w, _ in table)
        x = self.rng.random() * total
        for weight, make in table:
            x -= weight
            if x < 0:
                return make()
        return table[-1][1]()

    # -- to override --------------------------------------------------------------
    def steps(self) -> list[tuple[float, Callable[[], Node]]]:
        raise NotImplementedError

    def wrappers(self) -> list[tuple[float, Callable[[Node], Node]]]:
        return []

    def routine(self) -> tuple[str, Node, list[dict[str, str]]] | None:
        """A parameterised step for a SubTree: (tree ID, body, remappings of each call), or None."""
        return None

    # -- composition --------------------------------------------------------------
    def step(self) -> Node:
        return self.weighted(self.steps())

    def task(self) -> Document:
        count = self.pick((1, 2, 2, 3, 3, 3, 4, 4, 5))
        trees: list[TreeDef] = []
        routine = self.routine() if self.chance(0.12) else None
        parts = [self.step() for _ in range(count)]
        if routine is not None:
            tree_id, body, calls = routine
            call_nodes = [node("SubTree", ID=tree_id, **remap) for remap in calls]
            keep = parts[:self.rng.randrange(0, 2)]
            parts = keep + call_nodes if self.chance(0.5) else call_nodes + keep
            trees.append(TreeDef(tree_id, [body], {"ID": tree_id}))
        root = seq(*parts)
        wrappers = self.wrappers()
        if wrappers and self.chance(0.15):
            total = sum(w for w, _ in wrappers)
            x = self.rng.random() * total
            for weight, wrap in wrappers:
                x -= weight
                if x < 0:
                    root = wrap(root)
                    break
        main = TreeDef(MAIN, [root], {"ID": MAIN})
        attributes = {"BTCPP_format": "4"}
        if trees:
            attributes["main_tree_to_execute"] = MAIN
        return Document(attributes, [main] + trees)

    def document(self, attempts: int = 50) -> Document:
        for _ in range(attempts):
            doc = self.task()
            if document_size(doc) <= self.max_nodes and document_depth(doc) <= self.max_depth:
                return doc
        return doc


def retry(child: Node, n: int) -> Node:
    return node("RetryUntilSuccessful", child, num_attempts=n)


def guarded(condition: Node, action: Node) -> Node:
    return node("Fallback", condition, action)


def monitored(action: Node, condition: Node) -> Node:
    return node("Parallel", action, node("KeepRunningUntilFailure", condition), success_count=1, failure_count=1)


# ---------------------------------------------------------------------------- mobile base
class NavSampler(Sampler):
    """Tasks for ``mobile_base`` in one navigation world."""

    name = "mobile_base"

    def __init__(self, rng: random.Random, values: Mapping[str, Sequence[str]], **limits):
        super().__init__(rng, **limits)
        self.locations = [v for v in values.get("location", ()) if v != "dock"] or list(values["location"])
        self.doors = list(values.get("door", ()))
        self.objects = list(values.get("object", ()))

    def loc(self) -> str:
        return self.pick(self.locations)

    def move(self, location: str | None = None) -> Node:
        return node("MoveTo", location=location or self.loc())

    def plan_follow(self, goal: str | None = None) -> Node:
        plan = {"goal": goal or self.loc(), "path": "{path}"}
        if self.chance(0.3):
            plan["planner_id"] = self.pick(("AStar", "Dijkstra"))
        follow = {"path": "{path}"}
        if self.chance(0.3):
            follow["controller_id"] = self.pick(("PurePursuit", "Stanley"))
        return node("Sequence", node("ComputePathToPose", **plan), node("FollowPath", **follow))

    def go(self) -> Node:
        return self.plan_follow() if self.chance(0.2) else self.move()

    def recovery_action(self) -> Node:
        choice = self.pick(("ClearEntireCostmap", "Spin", "BackUp", "Wait"))
        attrs = {}
        if choice == "Spin" and self.chance(0.5):
            attrs["spin_dist"] = self.pick(("1.57", "3.14", "0.8"))
        if choice == "BackUp" and self.chance(0.5):
            attrs["backup_dist"] = self.pick(("0.3", "0.5", "1.0"))
        if choice == "Wait" and self.chance(0.6):
            attrs["wait_duration"] = self.pick(("1", "2", "5"))
        return node(choice, **attrs)

    def door_condition(self, door: str) -> Node:
        return node("IsDoorOpen", door=door)

    def battery_low(self) -> Node:
        attrs = {"min_battery": self.pick(("0.2", "0.25", "0.3"))} if self.chance(0.4) else {}
        return node("IsBatteryLow", **attrs)

    # patterns ------------------------------------------------------------------
    def waypoints(self) -> Node:
        return node("Sequence", *[self.move(l) for l in self.sample(self.locations, self.pick((2, 2, 3, 4)))])

    def door_passage(self) -> Node:
        door = self.pick(self.doors)
        opener = node("OpenDoor", door=door)
        if self.chance(0.3):
            opener = retry(opener, self.pick((2, 3)))
        return node("Sequence", guarded(self.door_condition(door), opener), self.move())

    def alternatives(self) -> Node:
        if self.chance(0.3):
            goal = self.loc()
            vias = self.sample([l for l in self.locations if l != goal], 2)
            return node("Fallback", *[node("Sequence", self.move(v), self.move(goal)) for v in vias])
        return node("Fallback", *[self.move(l) for l in self.sample(self.locations, self.pick((2, 2, 3)))])

    def retried(self) -> Node:
        return retry(self.go(), self.pick((2, 3, 3, 4, 5)))

    def recovery(self) -> Node:
        if self.chance(0.4):
            rescue = node(self.pick(("Sequence", "RoundRobin")),
                          *[self.recovery_action() for _ in range(self.pick((2, 3)))])
        else:
            rescue = self.recovery_action()
        return node("RecoveryNode", self.go(), rescue, number_of_retries=self.pick((1, 2, 3)))

    def battery(self) -> Node:
        return node("Fallback", node("Inverter", self.battery_low()), node("Sequence", node("GoToDock"), node("Charge")))

    def reactive(self) -> Node:
        if self.chance(0.5):
            return node("ReactiveSequence", node("Inverter", self.battery_low()), self.move())
        goal = self.loc()
        return node("ReactiveFallback", node("GoalReached", goal=goal), node("MoveTo", location=goal))

    def monitor(self) -> Node:
        return monitored(self.move(), node("Inverter", node("IsStuck")))

    def search(self) -> Node:
        target = self.pick(self.objects)
        found = "{" + target + "_location}"
        if self.chance(0.5):
            places = self.sample(self.locations, 2)
            looks = node("Fallback", *[node("Sequence", self.move(p), node("DetectObject", object=target,
                                                                           location=found)) for p in places])
        else:
            looks = node("Sequence", self.move(), node("DetectObject", object=target, location=found))
        return node("Sequence", looks, node("MoveTo", location=found))

    def check_object(self) -> Node:
        target, place = self.pick(self.objects), self.loc()
        return node("Sequence", self.move(place), guarded(node("IsObjectAt", object=target, location=place),
                                                          node("DetectObject", object=target)))

    def patrol(self) -> Node:
        return node("Repeat", node("Sequence", *[self.move(l) for l in self.sample(self.locations, 2)]),
                    num_cycles=self.pick((2, 3, 4)))

    def queue(self) -> Node:
        stops = self.sample(self.locations, self.pick((2, 3, 4)))
        return node("LoopString", node("MoveTo", location="{stop}"), queue=";".join(stops), value="{stop}")

    def timed(self) -> Node:
        return node("Timeout", self.go(), msec=self.pick((10000, 20000, 30000, 60000)))

    def optional(self) -> Node:
        return node("ForceSuccess", self.move())

    def choice(self) -> Node:
        door = self.pick(self.doors)
        a, b = self.sample(self.locations, 2)
        return node("IfThenElse", self.door_condition(door), self.move(a), self.move(b))

    def pause(self) -> Node:
        return node("Wait", wait_duration=self.pick(("1", "2", "3", "5", "10")))

    def replanning(self) -> Node:
        goal = self.loc()
        return node("PipelineSequence",
                    node("RateController", node("ComputePathToPose", goal=goal, path="{path}"),
                         hz=self.pick(("0.5", "1", "2"))),
                    node("FollowPath", path="{path}"))

    def steps(self):
        table = [(8, self.move), (5, self.waypoints), (3, self.plan_follow), (4, self.alternatives),
                 (4, self.retried), (4, self.recovery), (3, self.battery), (3, self.reactive),
                 (2, self.monitor), (2, self.patrol), (2, self.queue), (2, self.timed), (1, self.optional),
                 (1, self.pause), (1, self.replanning)]
        if self.doors:
            table += [(4, self.door_passage), (2, self.choice)]
        if self.objects:
            table += [(3, self.search), (1, self.check_object)]
        return table

    def wrappers(self):
        return [(3, lambda t: retry(t, self.pick((2, 3)))),
                (2, lambda t: node("Repeat", t, num_cycles=self.pick((2, 3)))),
                (3, lambda t: node("ReactiveSequence", node("Inverter", self.battery_low()), t)),
                (2, lambda t: monitored(t, node("Inverter", node("IsStuck")))),
                (1, lambda t: node("Timeout", t, msec=self.pick((60000, 120000))))]

    def routine(self):
        calls = [{"target": l} for l in self.sample(self.locations, self.pick((2, 3)))]
        if self.doors and self.chance(0.5):
            door = self.pick(self.doors)
            body = node("Sequence", guarded(self.door_condition(door), node("OpenDoor", door=door)),
                        node("MoveTo", location="{target}"))
            return "PassDoorTo", body, calls
        if self.chance(0.5):
            body = node("RecoveryNode", node("MoveTo", location="{target}"), self.recovery_action(),
                        number_of_retries=self.pick((1, 2)))
            return "RecoverTo", body, calls
        body = node("Sequence", node("MoveTo", location="{target}"), node("Wait", wait_duration=self.pick(("2", "5"))))
        return "VisitAndPause", body, calls


# ---------------------------------------------------------------------------- tabletop
class TabletopSampler(Sampler):
    """Tasks for ``tabletop_manipulator`` in the tabletop world."""

    name = "tabletop_manipulator"
    COLORS = ("red", "green", "blue", "yellow")
    SIZES = ("small", "medium", "large")

    def __init__(self, rng: random.Random, values: Mapping[str, Sequence[str]], **limits):
        super().__init__(rng, **limits)
        self.objects = list(values["object"])
        places = list(values["place"])
        self.bins = [p for p in places if p.startswith("bin_")]
        self.surfaces = [p for p in places if p not in self.objects and not p.startswith("bin_")]
        self.poses = [p for p in values.get("arm_pose", ()) if p in ("home", "ready")] or ["home"]

    def obj(self) -> str:
        return self.pick(self.objects)

    def target(self) -> str:
        return self.pick(self.bins) if self.chance(0.6) else self.pick(self.surfaces)

    def pick_place(self, obj: str | None = None, target: str | None = None) -> Node:
        obj = obj or self.obj()
        return node("Sequence", node("Pick", object=obj), node("Place", object=obj, target=target or self.target()))

    def arm(self) -> Node:
        return node("MoveArmTo", pose=self.pick(self.poses))

    # patterns ------------------------------------------------------------------
    def retried_pick(self) -> Node:
        obj = self.obj()
        return node("Sequence", retry(node("Pick", object=obj), self.pick((2, 3, 4))),
                    node("Place", object=obj, target=self.target()))

    def stack(self) -> Node:
        base, *tops = self.sample(self.objects, self.pick((2, 2, 3)))
        steps, below = [], base
        for top in tops:
            steps += [node("Pick", object=top), node("Stack", object=top, on=below)]
            below = top
        return node("Sequence", *steps)

    def unless_done(self) -> Node:
        obj, target = self.obj(), self.target()
        return guarded(node("IsObjectOn", object=obj, target=target), self.pick_place(obj, target))

    def detect(self) -> Node:
        attrs = {"object": "{cube}"}
        if self.chance(0.8):
            attrs["color"] = self.pick(self.COLORS)
        if self.chance(0.4):
            attrs["size"] = self.pick(self.SIZES)
        return node("Sequence", node("DetectObject", **attrs), node("Pick", object="{cube}"),
                    node("Place", object="{cube}", target=self.target()))

    def sort_loop(self) -> Node:
        color = self.pick(self.COLORS)
        body = node("Sequence", node("DetectObject", color=color, object="{cube}"), node("Pick", object="{cube}"),
                    node("Place", object="{cube}", target=f"bin_{color}"))
        return node("Repeat", body, num_cycles=self.pick((2, 3)))

    def queue(self) -> Node:
        items = self.sample(self.objects, self.pick((2, 3)))
        body = node("Sequence", node("Pick", object="{item}"), node("Place", object="{item}", target=self.target()))
        return node("LoopString", body, queue=";".join(items), value="{item}")

    def visible(self) -> Node:
        a, b = self.sample(self.objects, 2)
        target = self.target()
        if self.chance(0.5):
            return node("IfThenElse", node("IsObjectVisible", object=a), self.pick_place(a, target),
                        self.pick_place(b, target))
        return node("Sequence", node("IsObjectVisible", object=a), self.pick_place(a, target))

    def full_bin(self) -> Node:
        obj = self.obj()
        first, second = self.sample(self.bins, 2)
        return node("Sequence", node("Pick", object=obj),
                    node("Fallback", node("Sequence", node("Inverter", node("IsBinFull", bin=first)),
                                          node("Place", object=obj, target=first)),
                         node("Place", object=obj, target=second)))

    def alternatives(self) -> Node:
        obj = self.obj()
        first, second = self.sample(self.bins + self.surfaces, 2)
        return node("Sequence", node("Pick", object=obj),
                    node("Fallback", node("Place", object=obj, target=first), node("Place", object=obj, target=second)))

    def careful(self) -> Node:
        obj = self.obj()
        return node("Sequence", node("Pick", object=obj),
                    monitored(node("Place", object=obj, target=self.target()), node("IsHolding", object=obj)))

    def reactive(self) -> Node:
        obj = self.obj()
        return node("Sequence", node("Pick", object=obj),
                    node("ReactiveSequence", node("IsHolding", object=obj),
                         node("Place", object=obj, target=self.target())))

    def gripper(self) -> Node:
        return node("Sequence", guarded(node("IsGripperEmpty"), node("OpenGripper")), self.pick_place())

    def timed(self) -> Node:
        return node("Timeout", self.pick_place(), msec=self.pick((10000, 15000, 30000)))

    def hover(self) -> Node:
        return node("MoveArmTo", pose=self.pick(self.bins + self.surfaces))

    def steps(self):
        return [(8, self.pick_place), (5, self.retried_pick), (4, self.stack), (3, self.unless_done),
                (4, self.detect), (2, self.sort_loop), (2, self.queue), (3, self.visible), (2, self.full_bin),
                (3, self.alternatives), (2, self.careful), (2, self.reactive), (2, self.gripper), (2, self.timed),
                (3, self.arm), (1, self.hover), (1, lambda: node("OpenGripper")), (1, lambda: node("CloseGripper"))]

    def wrappers(self):
        return [(3, lambda t: retry(t, self.pick((2, 3)))),
                (2, lambda t: node("Repeat", t, num_cycles=self.pick((2, 3)))),
                (1, lambda t: node("Timeout", t, msec=self.pick((60000, 90000))))]

    def routine(self):
        objects = self.sample(self.objects, self.pick((2, 3)))
        if self.chance(0.5):
            target = self.target()
            calls = [{"cube": o, "dest": target if i == 0 else self.target()} for i, o in enumerate(objects)]
            body = node("Sequence", retry(node("Pick", object="{cube}"), self.pick((2, 3))),
                        node("Place", object="{cube}", target="{dest}"))
            return "PickAndPlace", body, calls
        calls = [{"cube": o} for o in objects]
        body = guarded(node("IsObjectOn", object="{cube}", target="bin_red"),
                       node("Sequence", node("Pick", object="{cube}"), node("Place", object="{cube}", target="bin_red")))
        return "BinIfNeeded", body, calls


# ---------------------------------------------------------------------------- inferred palettes
class InferredSampler(Sampler):
    """Tasks over a palette inferred from a mined tree; leaves keep attribute sets the tree used."""

    name = "inferred"

    def __init__(self, rng: random.Random, actions: Mapping[str, Sequence[dict]],
                 conditions: Mapping[str, Sequence[dict]], **limits):
        super().__init__(rng, **limits)
        self.actions = dict(sorted(actions.items()))
        self.conditions = dict(sorted(conditions.items()))

    def act(self) -> Node:
        name = self.pick(list(self.actions))
        return node(name, **self.pick(self.actions[name]))

    def cond(self) -> Node:
        name = self.pick(list(self.conditions))
        leaf = node(name, **self.pick(self.conditions[name]))
        return node("Inverter", leaf) if self.chance(0.2) else leaf

    def acts(self) -> Node:
        return node("Sequence", *[self.act() for _ in range(self.pick((2, 3)))])

    def steps(self):
        table = [(6, self.act), (3, self.acts),
                 (3, lambda: node("Fallback", self.act(), self.act())),
                 (3, lambda: retry(self.act(), self.pick((2, 3, 5)))),
                 (2, lambda: node("Repeat", self.acts(), num_cycles=self.pick((2, 3)))),
                 (2, lambda: node("Timeout", self.act(), msec=self.pick((5000, 10000, 30000)))),
                 (1, lambda: node("ForceSuccess", self.act()))]
        if self.conditions:
            table += [(3, lambda: guarded(self.cond(), self.act())),
                      (2, lambda: node("Sequence", self.cond(), self.act())),
                      (2, lambda: node("ReactiveSequence", self.cond(), self.act())),
                      (1, lambda: node("ReactiveFallback", self.cond(), self.act())),
                      (1, lambda: monitored(self.act(), self.cond())),
                      (2, lambda: node("IfThenElse", self.cond(), self.act(), self.act()))]
        return table

    def wrappers(self):
        return [(1, lambda t: retry(t, self.pick((2, 3)))),
                (1, lambda t: node("Repeat", t, num_cycles=self.pick((2, 3))))]
