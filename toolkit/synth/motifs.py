"""Task-shaped trees with plain-spoken descriptions: the synthetic dataset's ``motif`` source.

The grammar source (``toolkit/synth/grammar.py``) composes random patterns and
describes them node by node, so its failures are said as "if that fails". An
operator says *why* a step may fail instead: "if the door is shut and will not
open, go round", "if the battery is under 30%, charge first", "if the box is not
there, look on the next shelf". The stage-3 adapter wrote the right shapes for
easy tasks and wrong ones for every medium task, whose descriptions talk like
that. Each motif here is one such everyday pattern (a battery check before a
trip, a door on the way, a branch on what is seen, a search over places, a
detour, a grasp that may slip, a full bin, a job already done), drawn over a
shipped world's values and said in one of several phrasings written for this
module. A second batch (a battery watched during a trip, repeated looks,
replanning, recovery before a retry, patrols that return, sorting, a covered
cube, a drop from above, filling a bin, towers said bottom up) followed what
the stage-5 adapter still failed. The phrasings were written after reading
which *kinds* of benchmark task failed; none copies a benchmark sentence, and the builder's leakage check
(8-word overlap with any task description, or a tree identical to a reference
tree) drops any record that comes too close.

A motif is a function ``(rng, world) -> (tree, description)``; the tree is a
:class:`toolkit.tree.model.Node`, written out by the project's serializer.
"""

from __future__ import annotations

import random
from typing import Callable

from ..tree.model import Document, Node, TreeDef
from ..tree.serialize import serialize
from .words import preposition, value_forms

Tree = Node

#: nav worlds: places a route may visit, doors and the places beside them, objects
NAV = {
    "warehouse": {
        "places": ["shelf_a", "shelf_b", "shelf_c", "shelf_d", "packing", "loading", "staging", "aisle_west",
                   "aisle_east", "aisle_far_east"],
        "doors": {"door_a": ("door_a_west", "door_a_east")},
        "rooms": {},
        "objects": ["box_1", "box_2", "box_3"],
        "object_places": ["shelf_a", "shelf_b", "shelf_c", "shelf_d", "packing", "loading", "staging"],
    },
    "office": {
        "places": ["reception", "room_101", "meeting", "kitchen", "open_plan", "hall_west", "hall_middle",
                   "hall_east_end"],
        "doors": {},
        "rooms": {"door_101": "room_101", "door_meeting": "meeting", "door_kitchen": "kitchen"},
        "objects": ["parcel", "toolbox", "mug"],
        "object_places": ["reception", "room_101", "meeting", "kitchen", "open_plan"],
    },
}
CUBES = ["red_small", "green_medium", "blue_large", "yellow_small", "red_large", "blue_medium", "green_small",
         "yellow_large"]
BINS = ["bin_red", "bin_blue", "bin_green", "bin_yellow"]
SPOTS = ["zone_a", "zone_b", "spot_1", "spot_2", "spot_3", "spot_4", "spot_5", "spot_6"]
ARM_POSES = ["home", "ready"]
BATTERY = ["0.2", "0.25", "0.3", "0.4", "0.5", "0.6"]
#: the values DetectObject's colour and size ports take, by port
CUBE_PROPERTIES = {"color": ("red", "green", "blue", "yellow"), "size": ("small", "medium", "large")}


def node(tag: str, children=(), **attributes) -> Node:
    return Node(tag, attributes, list(children))


def to_xml(tree: Node) -> str:
    """The motif tree as a v4 document with one MainTree, written by the project's serializer."""
    return serialize(Document({"BTCPP_format": "4"}, [TreeDef("MainTree", [tree], {"ID": "MainTree"})]))


class Say:
    """Seeded choices of surface forms and phrasings."""

    def __init__(self, rng: random.Random):
        self.rng = rng

    def one(self, options):
        return options[self.rng.randrange(len(options))]

    def place(self, value: str) -> str:
        return self.one(value_forms(value))

    def places(self, values: list[str]) -> str:
        said = [self.place(v) for v in values]
        if len(said) == 1:
            return said[0]
        return ", ".join(said[:-1]) + self.one((" and then ", ", then ", " and finally ")) + said[-1]

    def put(self, target: str) -> str:
        """Where a cube is put, with its preposition: "into the red bin", "in zone A", "on spot 3"."""
        return f"{preposition(target)} {self.place(target)}"

    def percent(self, level: str) -> str:
        number = float(level)
        words = {0.5: ["half", "50%"], 0.25: ["a quarter", "25%"]}.get(number, [])
        return self.one(words + [f"{number * 100:g}%", f"{number * 100:g} percent"])

    def times(self, n: int) -> str:
        return self.one((str(n), ["zero", "one", "two", "three", "four", "five", "six"][n]))


def cap(text: str) -> str:
    return text[:1].upper() + text[1:]


def moves(values: list[str]) -> list[Tree]:
    return [node("MoveTo", location=v) for v in values]


def seq(children: list[Tree]) -> Tree:
    return children[0] if len(children) == 1 else node("Sequence", children)


def route(say: Say, world: dict, count: int, exclude=()) -> tuple[list[str], str]:
    stops = say.rng.sample([p for p in world["places"] if p not in exclude], count)
    verb = say.one(("go to", "drive to", "head to", "make your way to", "travel to"))
    return stops, f"{verb} {say.places(stops)}"


def from_start(say: Say, world: dict, stops: list[str], verbs: tuple[str, ...]) -> str:
    """A trip said "from A to B": A is where the robot already is, so it is no stop of the tree."""
    start = say.rng.choice([p for p in world["places"] if p not in stops])
    return f"{say.one(verbs)} from {say.place(start)} to {say.places(stops)}"


def charge(say: Say) -> str:
    return say.one(("go to the dock and charge", "recharge at the dock", "dock and top up the battery",
                    "head back to the charging dock and charge up", "charge at the docking station"))


# ------------------------------------------------------------------------------ navigation
def battery_first(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    level = say.one(BATTERY)
    stops, trip = route(say, world, rng.choice((1, 1, 2, 3)))
    if rng.random() < 0.35:
        trip = from_start(say, world, stops, ("drive", "go", "travel"))
    guard = node("Fallback", [node("Inverter", [node("IsBatteryLow", min_battery=level)]),
                              node("Sequence", [node("GoToDock"), node("Charge")])])
    tree = node("Sequence", [guard] + moves(stops))
    low = say.percent(level)
    text = say.one((
        f"{cap(trip)}. Before you leave, look at the battery: if it is under {low}, {charge(say)} first.",
        f"First make sure the battery is not below {low}; if it is, {charge(say)}. After that, {trip}.",
        f"{cap(trip)}, but if the charge is lower than {low} when you start, {charge(say)} beforehand.",
        f"Check the battery level before setting off. Below {low}? Then {charge(say)} first. Then {trip}.",
    ))
    return tree, text


def battery_instead(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    level = say.one(BATTERY)
    stops, trip = route(say, world, rng.choice((1, 1, 2)))
    if rng.random() < 0.35:
        trip = from_start(say, world, stops, ("take the robot", "send the robot", "drive"))
    tree = node("IfThenElse", [node("IsBatteryLow", min_battery=level),
                               node("Sequence", [node("GoToDock"), node("Charge")]), seq(moves(stops))])
    low = say.percent(level)
    text = say.one((
        f"{cap(trip)}, unless the battery is below {low}: in that case skip the trip and {charge(say)}.",
        f"If the battery has dropped under {low}, do not do the trip at all, just {charge(say)}. Otherwise {trip}.",
        f"Battery below {low} means no trip: {charge(say)} instead. With enough charge, {trip}.",
    ))
    return tree, text


def battery_midway(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    level = say.one(BATTERY)
    first, second = rng.sample(world["places"], 2)
    guard = node("Fallback", [node("Inverter", [node("IsBatteryLow", min_battery=level)]),
                              node("Sequence", [node("GoToDock"), node("Charge")])])
    tree = node("Sequence", [node("MoveTo", location=first), guard, node("MoveTo", location=second)])
    low = say.percent(level)
    a, b = say.place(first), say.place(second)
    text = say.one((
        f"Go to {a}. Once you are there, check the battery, and if it is under {low}, {charge(say)} "
        f"before you carry on to {b}.",
        f"Drive to {a} and then to {b}. On arrival at {a}, look at the battery: below {low}, "
        f"{charge(say)} on the way.",
        f"First stop: {a}. Then test the battery; should it read less than {low}, {charge(say)}. "
        f"Finish at {b}.",
    ))
    return tree, text


def _door_of(rng, world):
    """(door, side before it, goal beyond it, how the door is said) in either world."""
    if world["doors"]:
        door, (west, east) = rng.choice(sorted(world["doors"].items()))
        before = rng.choice((west, east))
        goal = rng.choice([p for p in world["places"]])
        return door, before, goal
    door, room = rng.choice(sorted(world["rooms"].items()))
    return door, None, room


def door_through(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    door, before, goal = _door_of(rng, world)
    check = node("Fallback", [node("IsDoorOpen", door=door), node("OpenDoor", door=door)])
    children = ([node("MoveTo", location=before)] if before else []) + [check, node("MoveTo", location=goal)]
    tree = node("Sequence", children)
    d, g = say.place(door), say.place(goal)
    if before:
        b = say.place(before)
        text = say.one((
            f"Go to {b}, then through {d} to {g}; if the door is closed, open it first.",
            f"Get to {g} by way of {d}: drive to {b}, open the door if it is shut, then go on.",
            f"Stop at {b}, check whether {d} is open, open it if not, and drive on to {g}.",
        ))
    else:
        text = say.one((
            f"Go through {d} into {g}; if the door is closed, open it first.",
            f"Get to {g}, opening {d} on the way if it is shut.",
            f"Check whether {d} is open, open it if not, and go on into {g}.",
        ))
    return tree, text


def door_or_around(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    door, before, goal = _door_of(rng, world)
    check = node("Fallback", [node("IsDoorOpen", door=door), node("OpenDoor", door=door)])
    main = node("Sequence", ([node("MoveTo", location=before)] if before else []) +
                [check, node("MoveTo", location=goal)])
    detour_via = rng.random() < 0.4
    via = rng.choice([p for p in world["places"] if p not in (goal, before)])
    other = node("Sequence", moves([via, goal])) if detour_via else node("MoveTo", location=goal)
    tree = node("Fallback", [main, other])
    d, g = say.place(door), say.place(goal)
    around = f"by way of {say.place(via)}" if detour_via else say.one(("another way", "by the other route",
                                                                     "the long way round"))
    approach = f" from {say.place(before)}" if before else ""
    text = say.one((
        f"Take the robot to {g} through {d}{approach}. A closed door should be opened; if it cannot be "
        f"opened, get to {g} {around} instead.",
        f"Reach {g}. Use {d}{approach}, opening it when it is shut, and if it stays stuck, go {around}.",
        f"Head for {g} via {d}{approach}. Should the door be closed, open it; if that fails, travel to {g} "
        f"{around}.",
    ))
    return tree, text


def door_skip(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    if world["rooms"]:
        door, room = rng.choice(sorted(world["rooms"].items()))
    else:
        door, room = "door_a", rng.choice(("door_a_east", "door_a_west"))
    after = rng.choice([p for p in world["places"] if p != room])
    tree = node("IfThenElse", [node("IsDoorOpen", door=door), node("Sequence", moves([room, after])),
                               node("MoveTo", location=after)])
    d, r, a = say.place(door), say.place(room), say.place(after)
    text = say.one((
        f"Visit {r} and then {a}. If {d} is closed, leave {r} out and go straight to {a}.",
        f"Look at {d} first: open means you stop at {r} on the way to {a}; shut means you go directly to {a}.",
        f"Make the rounds to {r} and {a}, skipping {r} whenever {d} is shut.",
    ))
    return tree, text


def object_branch(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    obj = rng.choice(world["objects"])
    spot = rng.choice(world["object_places"])
    yes = rng.choice([p for p in world["places"] if p != spot])
    home = rng.random() < 0.5
    no = node("GoToDock") if home else node("MoveTo", location=rng.choice(
        [p for p in world["places"] if p not in (spot, yes)]))
    no_text = say.one(("return to the dock", "go back to the dock", "head home to the dock")) if home \
        else f"go to {say.place(no.attributes['location'])}"
    test = node("IsObjectAt", object=obj, location=spot)
    if rng.random() < 0.5:
        branch = node("IfThenElse", [test, node("MoveTo", location=yes), no])
    else:
        branch = node("Fallback", [node("Sequence", [test, node("MoveTo", location=yes)]), no])
    tree = node("Sequence", [node("MoveTo", location=spot), branch])
    o, s, y = say.place(obj), say.place(spot), say.place(yes)
    text = say.one((
        f"Drive to {s} and see whether {o} is there. If it is, carry on to {y}; if not, {no_text}.",
        f"Go and check {s} for {o}. Found it there? Then go to {y}. Otherwise {no_text}.",
        f"At {s}, check if {o} has turned up: when it is there, report to {y}, and when it is missing, "
        f"{no_text}.",
    ))
    return tree, text


def search(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    obj = rng.choice(world["objects"])
    spots = rng.sample(world["object_places"], rng.choice((2, 2, 3)))
    looks = [node("Sequence", [node("MoveTo", location=s), node("DetectObject", object=obj, location="{found}")])
             for s in spots]
    report = rng.random() < 0.4
    end = rng.choice([p for p in world["places"] if p not in spots])
    tree = node("Fallback", looks)
    if report:
        tree = node("Sequence", [tree, node("MoveTo", location=end)])
    o = say.place(obj)
    first, rest = say.place(spots[0]), [say.place(s) for s in spots[1:]]
    then = f" and then come to {say.place(end)}" if report else ""
    text = say.one((
        f"Find {o}. Look for it at {first} first; if it is not there, try {' and after that '.join(rest)}{then}.",
        f"{cap(o)} is missing. Search {first}, then {', then '.join(rest)}, stopping at the first place "
        f"where you see it{then}.",
        f"Where is {o}? Check {first}; failing that, {', then '.join(rest)}{then}.",
    ))
    return tree, text


def detour(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    goal, via = rng.sample(world["places"], 2)
    tree = node("Fallback", [node("MoveTo", location=goal), node("Sequence", moves([via, goal]))])
    g, v = say.place(goal), say.place(via)
    blocked = say.one(("the direct way is blocked", "you cannot get through", "the drive fails",
                       "something is in the way"))
    text = say.one((
        f"Drive to {g}. If {blocked}, go by way of {v} and continue to {g} from there.",
        f"Get to {g}; should {blocked}, detour through {v} first and then on to {g}.",
        f"Head straight for {g}, and when {blocked}, take the route past {v} instead.",
    ))
    return tree, text


def drop_or_else(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    first, second, back = rng.sample(world["places"] + ["dock"], 3)
    tree = node("Sequence", [node("Fallback", moves([first, second])), node("MoveTo", location=back)])
    a, b, h = say.place(first), say.place(second), say.place(back)
    text = say.one((
        f"Make a delivery to {a} and then return to {h}. If you cannot reach {a}, drop it at {b} instead.",
        f"Bring this to {a}, or to {b} if {a} cannot be reached, and afterwards come back to {h}.",
        f"Deliver to {a} (when that is impossible, to {b}) and finish at {h}.",
    ))
    return tree, text


def monitored_trip(rng, world) -> tuple[Tree, str]:
    """The battery watched during the whole trip, not only at the start: a reactive guard."""
    say = Say(rng)
    level = say.one(BATTERY)
    stops, trip = route(say, world, rng.choice((2, 3, 3)))
    watched = node("ReactiveSequence", [node("Inverter", [node("IsBatteryLow", min_battery=level)]),
                                        seq(moves(stops))])
    tree = node("Fallback", [watched, node("Sequence", [node("GoToDock"), node("Charge")])])
    low = say.percent(level)
    text = say.one((
        f"{cap(trip)}. Keep watching the battery all along; as soon as it falls below {low}, give up the "
        f"round and {charge(say)}.",
        f"{cap(trip)} while monitoring the charge the whole time: if it ever drops under {low}, stop "
        f"where you are and {charge(say)}.",
        f"Watch the battery continuously and {trip}. The moment it reads less than {low}, abandon the trip "
        f"and {charge(say)}.",
    ))
    return tree, text


def look_again(rng, world) -> tuple[Tree, str]:
    """A search whose camera may miss the object: look several times at each place."""
    say = Say(rng)
    obj = rng.choice(world["objects"])
    spots = rng.sample(world["object_places"], rng.choice((1, 2, 2, 3)))
    n = rng.choice((2, 3, 4))
    looks = [node("Sequence", [node("MoveTo", location=s), node("RetryUntilSuccessful", [
        node("DetectObject", object=obj, location="{found}")], num_attempts=str(n))]) for s in spots]
    found = looks[0] if len(looks) == 1 else node("Fallback", looks)
    end = rng.choice([p for p in world["places"] if p not in spots]) if rng.random() < 0.6 else None
    tree = node("Sequence", [found, node("MoveTo", location=end)]) if end else found
    o, k = say.place(obj), say.times(n)
    where = say.place(spots[0]) + "".join(f", then {say.place(s)}" for s in spots[1:])
    then = f" Afterwards go to {say.place(end)} to report." if end else ""
    text = say.one((
        f"Look for {o} at {where}. The camera is unreliable, so at each place look up to {k} times "
        f"before moving on.{then}",
        f"Search {where} for {o}, trying the detection as many as {k} times per place.{then}",
        f"Find {o}: check {where}, and since a single look can miss it, repeat the look up to {k} "
        f"times at every stop.{then}",
    ))
    return tree, text


def replan_trip(rng, world) -> tuple[Tree, str]:
    """Driving while the path is replanned at a fixed rate, one leg per goal."""
    say = Say(rng)
    goals = rng.sample(world["places"], rng.choice((1, 2, 2)))
    hz = rng.choice(("0.5", "1.0", "2.0"))
    legs = [node("PipelineSequence", [node("RateController", [node("ComputePathToPose", goal=g, path="{path}")],
                                           hz=hz), node("FollowPath", path="{path}")]) for g in goals]
    tree = seq(legs)
    rate = say.one({"0.5": ("every two seconds", "at 0.5 Hz"), "1.0": ("once a second", "every second", "at 1 Hz"),
                    "2.0": ("twice a second", "at 2 Hz")}[hz])
    where = say.places(goals)
    text = say.one((
        f"Drive to {where}, replanning the path {rate} as you go, since the way may change.",
        f"Go to {where}. Do not trust a single plan: recompute it {rate} while following it.",
        f"Navigate to {where} with a path that is planned again {rate} during the drive.",
    ))
    return tree, text


def plan_recover(rng, world) -> tuple[Tree, str]:
    """Plan and follow a path; on failure run a recovery and try again, a bounded number of times."""
    say = Say(rng)
    goal = rng.choice(world["places"])
    n = rng.choice((1, 2, 3, 4))
    kind = rng.choice(("costmap", "wait", "backup", "spin"))
    recovery = {"costmap": node("ClearEntireCostmap"), "wait": node("Wait", wait_duration="2.0"),
                "backup": node("BackUp", backup_dist="0.5", backup_speed="0.1"),
                "spin": node("Spin", spin_dist="1.57")}[kind]
    said = {"costmap": say.one(("clear the costmap", "wipe the costmap")),
            "wait": say.one(("wait two seconds", "pause for 2 seconds")),
            "backup": say.one(("back up half a metre", "reverse 0.5 m")),
            "spin": say.one(("turn on the spot a quarter turn", "spin 1.57 radians"))}[kind]
    if rng.random() < 0.5:
        attempt = node("Sequence", [node("ComputePathToPose", goal=goal, path="{path}"),
                                    node("FollowPath", path="{path}")])
        how = "Plan a path to {g} and follow it"
    else:
        attempt = node("MoveTo", location=goal)
        how = "Drive to {g}"
    tree = node("RecoveryNode", [attempt, recovery], number_of_retries=str(n))
    g, k = say.place(goal), say.times(n)
    text = say.one((
        f"{how.format(g=g)}. When it fails, {said} and try again, at most {k} times.",
        f"{how.format(g=g)}; each time that does not work, {said} before retrying (up to {k} retries).",
        f"{how.format(g=g)}, recovering from a failure by having the robot {said} and then trying once more; "
        f"allow {k} such recoveries.",
    ))
    return tree, text


def stuck_or_wait(rng, world) -> tuple[Tree, str]:
    """Two recoveries told apart: stuck means detour, anything else means wait and retry."""
    say = Say(rng)
    goal, via = rng.sample(world["places"], 2)
    n = rng.choice((2, 3, 4))
    recovery = node("Fallback", [node("Sequence", [node("IsStuck"), node("MoveTo", location=via)]),
                                 node("Wait", wait_duration="1.0")])
    tree = node("RecoveryNode", [node("MoveTo", location=goal), recovery], number_of_retries=str(n))
    g, v, k = say.place(goal), say.place(via), say.times(n)
    text = say.one((
        f"Go to {g}. If the robot is stuck, move it over to {v} and carry on from there; for any other "
        f"failure just wait a second and retry. At most {k} retries.",
        f"Head for {g}, retrying up to {k} times: when it has got stuck, first go to {v}; otherwise pause "
        f"for one second before the next try.",
    ))
    return tree, text


def there_and_back(rng, world) -> tuple[Tree, str]:
    """A patrol that returns: out, along, back; or laps between two places."""
    say = Say(rng)
    a, b = rng.sample(world["places"], 2)
    if rng.random() < 0.5:
        tree = node("Sequence", moves([a, b, a]))
        x, y = say.place(a), say.place(b)
        text = say.one((
            f"Go out to {x}, drive over to {y}, and come back to {x}.",
            f"Patrol once: start by going to {x}, walk to {y}, then return to {x}.",
            f"Visit {x} and {y}, and finish back at {x}.",
        ))
        return tree, text
    n = rng.choice((2, 3, 4))
    tree = node("Repeat", [node("Sequence", moves([a, b]))], num_cycles=str(n))
    x, y, k = say.place(a), say.place(b), say.times(n)
    text = say.one((
        f"Patrol between {x} and {y}, {k} laps in all.",
        f"Go back and forth: {x}, then {y}, and repeat that {k} times.",
        f"Do {k} rounds of {x} followed by {y}.",
    ))
    return tree, text


def errand(rng, world) -> tuple[Tree, str]:
    """No branch at all: most tasks are a list of stops, and a model that learnt only branches adds some."""
    say = Say(rng)
    stops = rng.sample(world["places"], rng.choice((1, 2, 2, 3, 3, 4)))
    end = rng.choice((None, None, "dock", "GoToDock"))
    children = moves(stops)
    if end == "dock":
        children.append(node("MoveTo", location="dock"))
    elif end == "GoToDock":
        children.append(node("GoToDock"))
    tree = seq(children)
    said = [say.place(v) for v in stops]
    listed = say.places(stops)
    home = "" if end is None else say.one((", and park back on the dock at the end", ", then return to the dock",
                                           "; finish at the charging dock", ", and head home to the dock afterwards"))
    start = rng.choice([p for p in world["places"] if p not in stops])
    text = say.one((
        f"{cap(say.one(('stop at', 'visit', 'call at', 'go to')))} {listed}{home}.",
        f"Do a round: {', '.join(said)}{home}.",
        f"From {say.place(start)}, {say.one(('drive to', 'head over to', 'make your way to'))} {listed}{home}.",
        f"I need you at {said[0]}" + (f", then at {', then at '.join(said[1:])}" if len(said) > 1 else "")
        + f"{home}.",
    ))
    return tree, text


# ------------------------------------------------------------------------------ manipulation
def bin_or_spot(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    cube = rng.choice(CUBES)
    bin_, spot = rng.choice(BINS), rng.choice(SPOTS)
    tree = node("Sequence", [node("Pick", object=cube), node("Fallback", [
        node("Sequence", [node("Inverter", [node("IsBinFull", bin=bin_)]), node("Place", object=cube, target=bin_)]),
        node("Place", object=cube, target=spot)])])
    c, b, s = say.place(cube), say.place(bin_), say.put(spot)
    text = say.one((
        f"Put {c} in {b}, but check the bin first: when it is full, set the cube down {s} instead.",
        f"Pick up {c} and drop it into {b}; if there is no room left in {b}, put it {s}.",
        f"Move {c} to {b}. A full bin means it goes {s} instead.",
    ))
    return tree, text


def already_there(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    cube = rng.choice(CUBES)
    target = rng.choice(BINS + SPOTS)
    tree = node("Fallback", [node("IsObjectOn", object=cube, target=target),
                             node("Sequence", [node("Pick", object=cube), node("Place", object=cube, target=target)])])
    c, t = say.place(cube), say.put(target)
    text = say.one((
        f"{cap(c)} should be {t}. If it already sits there, leave everything alone; otherwise pick it up "
        f"and put it there.",
        f"Check whether {c} is {t} already. If not, move it there.",
        f"Make sure {c} ends up {t}, without touching anything when it is already there.",
    ))
    return tree, text


def careful_grasp(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    cube = rng.choice(CUBES)
    target = rng.choice(BINS + SPOTS)
    n = rng.choice((2, 3, 4, 5))
    grasp = node("RetryUntilSuccessful", [node("Sequence", [node("Pick", object=cube), node("IsHolding", object=cube)])],
                 num_attempts=str(n))
    tree = node("Sequence", [grasp, node("Place", object=cube, target=target)])
    c, t, k = say.place(cube), say.put(target), say.times(n)
    text = say.one((
        f"Put {c} {t}. Grasps are unreliable, so after picking make sure the gripper is holding it, "
        f"and try again if not, {k} attempts at most.",
        f"Pick {c}, confirm it is held (retry the grasp up to {k} times if it slipped) and place it {t}.",
        f"Put {c} {t}; the gripper sometimes loses its hold, so check it holds the cube and re-grasp, "
        f"up to {k} tries.",
    ))
    return tree, text


def tower(rng, world) -> tuple[Tree, str]:
    """A stack built bottom up: each upper cube is picked and stacked on the one below (never on itself)."""
    say = Say(rng)
    cubes = rng.sample(CUBES, rng.choice((2, 3)))
    children: list[Tree] = []
    spot = rng.choice(SPOTS) if rng.random() < 0.35 else None
    if spot:
        children += [node("Pick", object=cubes[0]), node("Place", object=cubes[0], target=spot)]
    for lower, upper in zip(cubes, cubes[1:]):
        children += [node("Pick", object=upper), node("Stack", object=upper, on=lower)]
    pose = rng.choice(ARM_POSES) if rng.random() < 0.6 else None
    if pose:
        children.append(node("MoveArmTo", pose=pose))
    tree = node("Sequence", children)
    said = [say.place(c) for c in cubes]
    after = f" Then move the arm to {say.place(pose)}." if pose else ""
    where = f" {say.put(spot)}" if spot else ""
    order = ", then ".join(said[1:])
    layers = f"{said[0]} at the bottom" + (f", {said[1]} in the middle and {said[2]} on top" if len(said) > 2
                                            else f" and {said[1]} on top")
    options = [
        f"Build a tower{where}: {layers}.{after}",
        f"Make a stack{where} with {layers}.{after}",
    ]
    if not spot:
        options += [
            f"Stack a tower on {said[0]}: {order} on top, in that order.{after}",
            f"Build a stack with {said[0]} as its base and {order} above it.{after}",
            f"Put {said[1]} on top of {said[0]}" + (f", and {said[2]} on top of {said[1]}" if len(said) > 2 else "")
            + f".{after}",
        ]
    else:
        options.append(f"Set {said[0]} down{where} and stack {order} on it, bottom to top.{after}")
    return tree, say.one(options)


def seen_or_other(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    first, second = rng.sample(CUBES, 2)
    target = rng.choice(BINS + SPOTS)
    tree = node("IfThenElse", [node("IsObjectVisible", object=first),
                               node("Sequence", [node("Pick", object=first), node("Place", object=first, target=target)]),
                               node("Sequence", [node("Pick", object=second), node("Place", object=second, target=target)])])
    a, b, t = say.place(first), say.place(second), say.put(target)
    text = say.one((
        f"Put {a} {t}. If you cannot see {a} on the table, use {b} instead.",
        f"Look for {a}: when it is visible, put it {t}; when it is not, put {b} there.",
        f"Place {a} {t}, or {b} if {a} is nowhere to be seen.",
    ))
    return tree, text


def find_by_colour(rng, world) -> tuple[Tree, str]:
    say = Say(rng)
    colour = rng.choice(CUBE_PROPERTIES["color"])
    target = rng.choice(BINS + SPOTS)
    size = rng.choice(("any", "any", "small", "medium", "large"))
    attributes = {"color": colour, "size": size, "object": "{cube}"}
    tree = node("Sequence", [node("DetectObject", **attributes), node("Pick", object="{cube}"),
                             node("Place", object="{cube}", target=target)])
    pose = rng.choice(ARM_POSES) if rng.random() < 0.4 else None
    if pose:
        tree.children.append(node("MoveArmTo", pose=pose))
    kind = f"{colour} cube" if size == "any" else f"{size} {colour} cube"
    t = say.put(target)
    after = f", then park the arm at {say.place(pose)}" if pose else ""
    text = say.one((
        f"Find a {kind} on the table and put it {t}{after}.",
        f"Somewhere there is a {kind}; locate it, pick it up and place it {t}{after}.",
        f"Look for a {kind}, grab it and drop it {t}{after}.",
    ))
    return tree, text


def sort_group(rng, world) -> tuple[Tree, str]:
    """Every cube of a colour (or a size) into a bin, without naming the cubes: detect, pick, place, repeated."""
    say = Say(rng)
    prop = rng.choice(("color", "size"))
    kinds = rng.sample(CUBE_PROPERTIES[prop], rng.choice((1, 2, 2)))
    bins = rng.sample(BINS, len(kinds))
    counts = [rng.choice((1, 2, 2, 3)) for _ in kinds]
    rounds = []
    for kind, bin_, count in zip(kinds, bins, counts):
        body = node("Sequence", [node("DetectObject", **{prop: kind, "object": "{cube}"}), node("Pick", object="{cube}"),
                                 node("Place", object="{cube}", target=bin_)])
        rounds.append(body if count == 1 else node("Repeat", [body], num_cycles=str(count)))
    tree = seq(rounds)
    jobs = []
    for kind, bin_, count in zip(kinds, bins, counts):
        noun = f"{kind} cube" + ("" if count == 1 else "s")
        many = {1: "the", 2: say.one(("both", "the two"))}.get(count, f"all {say.times(count)}")
        jobs.append(f"{many} {noun} into {say.place(bin_)}")
    text = say.one((
        f"Sort by {'colour' if prop == 'color' else 'size'}: {'; '.join(jobs)}.",
        f"Clear the table of {' and '.join(k for k in kinds)} cubes: {', and '.join(jobs)}.",
        f"Find and move {' and '.join(jobs)}, whichever cubes those are.",
    ))
    return tree, text


def uncover(rng, world) -> tuple[Tree, str]:
    """A cube that may be covered by another: move the cover off first, only when it is there."""
    say = Say(rng)
    cube, cover = rng.sample(CUBES, 2)
    spot = rng.choice(SPOTS)
    target = rng.choice([t for t in BINS + SPOTS if t != spot])
    tree = node("Sequence", [
        node("Fallback", [node("IsObjectVisible", object=cube),
                          node("Sequence", [node("Pick", object=cover), node("Place", object=cover, target=spot)])]),
        node("Pick", object=cube), node("Place", object=cube, target=target)])
    c, v, s, t = say.place(cube), say.place(cover), say.put(spot), say.put(target)
    text = say.one((
        f"Move {c} {t}. It might be buried under {v}; in that case first set {v} down {s}.",
        f"Put {c} {t}. When {v} is lying on it, lift {v} off and put it {s} before you start; "
        f"when {c} is clear, leave {v} alone.",
        f"Get {c} {t}, first moving {v} out of the way ({s}) if it covers {c}.",
    ))
    return tree, text


def drop_over(rng, world) -> tuple[Tree, str]:
    """Carry a cube over a bin and let go, instead of placing it."""
    say = Say(rng)
    cube, bin_ = rng.choice(CUBES), rng.choice(BINS)
    tree = node("Sequence", [node("Pick", object=cube), node("MoveArmTo", pose=bin_), node("OpenGripper")])
    c, b = say.place(cube), say.place(bin_)
    text = say.one((
        f"Pick up {c}, hold it above {b} and open the gripper to drop it in.",
        f"Drop {c} into {b} from above: take it, swing the arm over the bin, and release.",
        f"Grab {c}, move the arm over {b} and let it fall by opening the gripper.",
    ))
    return tree, text


def fill_bin(rng, world) -> tuple[Tree, str]:
    """Put cubes into a bin until it is full, checking before every cube."""
    say = Say(rng)
    bin_ = rng.choice(BINS)
    n = rng.choice((3, 4, 5, 6))
    prop = rng.choice((None, None, "color", "size"))
    detect = {"object": "{cube}"}
    kind = "cube"
    if prop:
        value = rng.choice(CUBE_PROPERTIES[prop])
        detect[prop] = value
        kind = f"{value} cube"
    one = node("Sequence", [node("DetectObject", **detect), node("Pick", object="{cube}"),
                            node("Place", object="{cube}", target=bin_)])
    tree = node("RetryUntilSuccessful", [node("Fallback", [node("IsBinFull", bin=bin_), node("ForceFailure", [one])])],
                num_attempts=str(n))
    pose = rng.choice(ARM_POSES) if rng.random() < 0.5 else None
    if pose:
        tree = node("Sequence", [tree, node("MoveArmTo", pose=pose)])
    b, k = say.place(bin_), say.times(n)
    after = f" When you are done, move the arm to {say.place(pose)}." if pose else ""
    text = say.one((
        f"Keep putting any {kind} you find into {b} until the bin is full; check it before each one, and "
        f"try at most {k} rounds.{after}",
        f"Fill {b} with {kind}s from the table, stopping as soon as it is full (it may be full already), "
        f"at most {k} cubes.{after}",
        f"Load {kind}s into {b} one at a time, looking at whether it is full before every cube; "
        f"no more than {k} goes.{after}",
    ))
    return tree, text


def pick_and_place(rng, world) -> tuple[Tree, str]:
    """No branch at all: move one or two cubes, or pick one and hold it at a pose."""
    say = Say(rng)
    if rng.random() < 0.25:
        cube, pose = rng.choice(CUBES), rng.choice(ARM_POSES)
        tree = node("Sequence", [node("Pick", object=cube), node("MoveArmTo", pose=pose)])
        c, p = say.place(cube), say.place(pose)
        text = say.one((f"Pick up {c} and hold it at {p}.", f"Grab {c} and bring it to {p}, keeping hold of it.",
                        f"Lift {c} and wait at {p} with it in the gripper."))
        return tree, text
    cubes = rng.sample(CUBES, rng.choice((1, 1, 2)))
    targets = [rng.choice(BINS + SPOTS) for _ in cubes]
    children: list[Tree] = []
    for cube, target in zip(cubes, targets):
        children += [node("Pick", object=cube), node("Place", object=cube, target=target)]
    pose = rng.choice(ARM_POSES) if rng.random() < 0.4 else None
    if pose:
        children.append(node("MoveArmTo", pose=pose))
    tree = node("Sequence", children)
    jobs = [f"{say.place(c)} {say.put(t)}" for c, t in zip(cubes, targets)]
    after = f", then send the arm to {say.place(pose)}" if pose else ""
    text = say.one((
        f"Put {' and '.join(jobs)}{after}.",
        f"Move {', then '.join(jobs)}{after}.",
        f"Tidy up: {'; '.join(jobs)}{after}.",
    ))
    return tree, text


NAV_MOTIFS: dict[str, Callable] = {
    "battery_first": battery_first, "battery_instead": battery_instead, "battery_midway": battery_midway,
    "door_through": door_through, "door_or_around": door_or_around, "door_skip": door_skip,
    "object_branch": object_branch, "search": search, "detour": detour, "drop_or_else": drop_or_else,
    "monitored_trip": monitored_trip, "look_again": look_again, "replan_trip": replan_trip,
    "plan_recover": plan_recover, "stuck_or_wait": stuck_or_wait, "there_and_back": there_and_back,
}
#: drawn at their own share: without them a motif-trained model puts a branch into plain lists of steps
PLAIN_MOTIFS: dict[str, tuple[str, Callable]] = {"errand": ("nav", errand), "pick_and_place": ("manip", pick_and_place)}
PLAIN_SHARE = 0.3
MANIP_MOTIFS: dict[str, Callable] = {
    "bin_or_spot": bin_or_spot, "already_there": already_there, "careful_grasp": careful_grasp, "tower": tower,
    "seen_or_other": seen_or_other, "find_by_colour": find_by_colour, "sort_group": sort_group,
    "uncover": uncover, "drop_over": drop_over, "fill_bin": fill_bin,
}


def draw(rng: random.Random) -> tuple[str, str, str, str, str]:
    """One motif sample: (motif, palette, world, xml, description)."""
    if rng.random() < PLAIN_SHARE:
        name = rng.choice(sorted(PLAIN_MOTIFS))
        domain, motif = PLAIN_MOTIFS[name]
        if domain == "nav":
            world = rng.choice(("warehouse", "office"))
            tree, text = motif(rng, NAV[world])
            return name, "mobile_base", world, to_xml(tree), text
        tree, text = motif(rng, None)
        return name, "tabletop_manipulator", "tabletop", to_xml(tree), text
    if rng.random() < 0.6:
        name = rng.choice(sorted(NAV_MOTIFS))
        world = rng.choice(("warehouse", "office"))
        tree, text = NAV_MOTIFS[name](rng, NAV[world])
        return name, "mobile_base", world, to_xml(tree), text
    name = rng.choice(sorted(MANIP_MOTIFS))
    tree, text = MANIP_MOTIFS[name](rng, None)
    return name, "tabletop_manipulator", "tabletop", to_xml(tree), text
