"""The start of one episode: a world's defaults, a task's ``initial`` overrides, then its faults.

Tasks change the world in two ways. ``initial`` states facts (the robot starts
at the packing station, door A is closed, the battery is at 40%); faults are
the adversities that make the easy tree wrong (a corridor blocked by a pallet,
a jammed door, a planner that fails, a sensor that misses). Both are checked
here, with a message naming the bad key or value, before any physics exists,
and folded into one :class:`Scenario` so that the MJCF, the costmap and the
skills all start from the same facts. Faults are applied after ``initial``,
in list order; the only randomness (where a drain spike starts, where a
displaced box went, when not given) comes from ``numpy.random.default_rng(seed)``.

Faults::

    {kind: corridor_blocked, corridor: NAME}         an obstacle fills the corridor's region
    {kind: door_closed, door: NAME}                  the door starts closed
    {kind: door_jammed, door: NAME}                  closed, and OpenDoor fails on it
    {kind: battery_low, level: 0.15}                 the battery starts at this level
    {kind: battery_drain_spike, factor: 3.0, after_m: M}
                                                     after M metres driven, drain is multiplied
    {kind: planner_failure, count: 1}                the first N plans (ComputePathToPose, MoveTo,
                                                     GoToDock) fail
    {kind: sensor_false_negative, count: 1, sensor: S}
                                                     the first N positive readings of S (DetectObject,
                                                     IsDoorOpen or IsObjectAt; all three if omitted)
                                                     come back negative
    {kind: object_missing, object: NAME}             the box is not in the world
    {kind: object_displaced, object: NAME, to: LOC}  the box is at another location
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from ..base import SimError

if TYPE_CHECKING:  # pragma: no cover
    from .world import NavWorld

SENSORS = ("DetectObject", "IsDoorOpen", "IsObjectAt")
INITIAL_KEYS = ("robot", "doors", "battery", "boxes")

#: kind -> (required argument, {optional argument: default}); None defaults are drawn or derived
FAULTS: dict[str, tuple[tuple[str, ...], dict[str, Any]]] = {
    "corridor_blocked": (("corridor",), {}),
    "door_closed": (("door",), {}),
    "door_jammed": (("door",), {}),
    "battery_low": ((), {"level": 0.15}),
    "battery_drain_spike": ((), {"factor": 3.0, "after_m": None}),
    "planner_failure": ((), {"count": 1}),
    "sensor_false_negative": ((), {"count": 1, "sensor": None}),
    "object_missing": (("object",), {}),
    "object_displaced": (("object",), {"to": None}),
}


@dataclass
class Scenario:
    robot: tuple[float, float, float]
    start_location: str | None
    doors_open: dict[str, bool]
    jammed: set[str]
    battery: float
    #: box name -> (x, y), or None when the box is not in the world
    boxes: dict[str, tuple[float, float] | None]
    blocked: list[str]
    planner_failures: int = 0
    #: sensor skill -> how many positive readings still come back negative
    false_negatives: dict[str, int] = field(default_factory=dict)
    drain_factor: float = 1.0
    drain_after_m: float = 0.0
    #: the faults with every default filled in, as applied (for reports)
    faults: list[dict] = field(default_factory=list)


def build_scenario(world: "NavWorld", initial: Mapping[str, Any] | None, faults: Sequence[Mapping[str, Any]],
                   seed: int = 0) -> Scenario:
    rng = np.random.default_rng(seed)
    start = world.locations[world.robot.start]
    scenario = Scenario(robot=(start.x, start.y, start.yaw), start_location=start.name,
                        doors_open={d.name: d.open for d in world.doors.values()}, jammed=set(),
                        battery=world.robot.battery.level,
                        boxes={b.name: (b.x, b.y) for b in world.boxes.values()}, blocked=[])
    _apply_initial(world, scenario, initial or {})
    if faults is None:
        faults = ()
    if not isinstance(faults, (list, tuple)):
        raise SimError("faults must be a list of mappings, each with a kind")
    for index, fault in enumerate(faults):
        _apply_fault(world, scenario, fault, index, rng)
    return scenario


# --------------------------------------------------------------------------- initial
def _apply_initial(world: "NavWorld", scenario: Scenario, initial: Mapping[str, Any]) -> None:
    if not isinstance(initial, Mapping):
        raise SimError("initial must be a mapping (robot, doors, battery, boxes)")
    for key in initial:
        if key not in INITIAL_KEYS:
            raise SimError(f"initial: unknown key {key!r} for a navigation world; use {', '.join(INITIAL_KEYS)}")
    if "robot" in initial:
        scenario.robot, scenario.start_location = _robot_pose(world, initial["robot"])
    for door, state in (initial.get("doors") or {}).items():
        _known(world.doors, door, "door", "initial doors")
        if state in ("open", True):
            scenario.doors_open[door] = True
        elif state in ("closed", False):
            scenario.doors_open[door] = False
        else:
            raise SimError(f"initial doors: {door} must be open or closed, not {state!r}")
    if "battery" in initial:
        scenario.battery = _fraction(initial["battery"], "initial battery")
    for box, where in (initial.get("boxes") or {}).items():
        _known(world.boxes, box, "box", "initial boxes")
        if where is None or where in ("absent", "missing"):
            scenario.boxes[box] = None
            continue
        scenario.boxes[box] = _place(world, where, f"initial boxes: {box}")


def _robot_pose(world: "NavWorld", value: Any) -> tuple[tuple[float, float, float], str | None]:
    if isinstance(value, str):
        loc = world.locations.get(value)
        if loc is None:
            raise SimError(f"initial robot: {value!r} is not a location of {world.name} "
                           f"(locations: {', '.join(world.locations)})")
        return (loc.x, loc.y, loc.yaw), loc.name
    if isinstance(value, (list, tuple)) and len(value) in (2, 3) and all(_is_number(v) for v in value):
        x, y = float(value[0]), float(value[1])
        yaw = float(value[2]) if len(value) == 3 else 0.0
        width, depth = world.size
        if not (0 <= x <= width and 0 <= y <= depth):
            raise SimError(f"initial robot: ({x:g}, {y:g}) is off the floor")
        return (x, y, yaw), world.nearest_location(x, y, world.tolerance)
    raise SimError(f"initial robot must be a location name or [x, y(, yaw)], not {value!r}")


# --------------------------------------------------------------------------- faults
def _apply_fault(world: "NavWorld", scenario: Scenario, fault: Any, index: int, rng) -> None:
    where = f"fault #{index + 1}"
    if not isinstance(fault, Mapping) or "kind" not in fault:
        raise SimError(f"{where} must be a mapping with a kind ({', '.join(FAULTS)})")
    kind = fault["kind"]
    if kind not in FAULTS:
        import difflib

        close = difflib.get_close_matches(str(kind), list(FAULTS), n=1)
        raise SimError(f"{where}: unknown fault kind {kind!r} in a navigation world"
                       + (f"; did you mean {close[0]!r}?" if close else f"; known: {', '.join(FAULTS)}"))
    required, optional = FAULTS[kind]
    for key in fault:
        if key != "kind" and key not in required and key not in optional:
            allowed = ", ".join(list(required) + list(optional)) or "none"
            raise SimError(f"{where} ({kind}): unknown argument {key!r} (arguments: {allowed})")
    for key in required:
        if key not in fault:
            raise SimError(f"{where} ({kind}) needs the argument {key!r}")
    args = {key: fault.get(key, default) for key, default in optional.items()}
    args.update({key: fault[key] for key in required})
    where = f"{where} ({kind})"
    if kind == "corridor_blocked":
        _known(world.corridors, args["corridor"], "corridor", where)
        if args["corridor"] not in scenario.blocked:
            scenario.blocked.append(args["corridor"])
    elif kind in ("door_closed", "door_jammed"):
        _known(world.doors, args["door"], "door", where)
        scenario.doors_open[args["door"]] = False
        if kind == "door_jammed":
            scenario.jammed.add(args["door"])
    elif kind == "battery_low":
        scenario.battery = _fraction(args["level"], f"{where}: level")
    elif kind == "battery_drain_spike":
        factor = args["factor"]
        if not _is_number(factor) or factor < 1:
            raise SimError(f"{where}: factor must be a number >= 1, not {factor!r}")
        after = args["after_m"]
        if after is None:
            after = round(float(rng.uniform(1.0, 5.0)), 3)
        elif not _is_number(after) or after < 0:
            raise SimError(f"{where}: after_m must be a distance >= 0 in metres, not {after!r}")
        scenario.drain_factor, scenario.drain_after_m = float(factor), float(after)
        args["after_m"] = after
    elif kind == "planner_failure":
        scenario.planner_failures += _count(args["count"], where)
    elif kind == "sensor_false_negative":
        count = _count(args["count"], where)
        sensor = args["sensor"]
        if sensor is not None and sensor not in SENSORS:
            raise SimError(f"{where}: sensor must be one of {', '.join(SENSORS)}, not {sensor!r}")
        for name in ([sensor] if sensor else SENSORS):
            scenario.false_negatives[name] = scenario.false_negatives.get(name, 0) + count
    elif kind == "object_missing":
        _known(world.boxes, args["object"], "object", where)
        scenario.boxes[args["object"]] = None
    elif kind == "object_displaced":
        box = args["object"]
        _known(world.boxes, box, "object", where)
        target = args["to"]
        if target is None:
            here = scenario.boxes[box]
            current = world.nearest_location(*here) if here is not None else None
            choices = [n for n, loc in world.locations.items() if n != current and loc.kind != "dock"]
            if not choices:
                raise SimError(f"{where}: no other location to move {box!r} to")
            target = choices[int(rng.integers(len(choices)))]
            args["to"] = target
        scenario.boxes[box] = _place(world, target, where)
    scenario.faults.append({"kind": kind, **args})


# --------------------------------------------------------------------------- small checks
def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _fraction(value: Any, what: str) -> float:
    if not _is_number(value) or not 0 <= value <= 1:
        raise SimError(f"{what} must be a charge fraction between 0 and 1, not {value!r}")
    return float(value)


def _count(value: Any, what: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < 1:
        raise SimError(f"{what}: count must be a whole number >= 1, not {value!r}")
    return value


def _known(names: Mapping[str, Any], name: Any, kind: str, where: str) -> None:
    if name not in names:
        import difflib

        close = difflib.get_close_matches(str(name), list(names), n=1)
        known = ", ".join(names) or "none"
        raise SimError(f"{where}: {name!r} is not a {kind} of this world"
                       + (f"; did you mean {close[0]!r}?" if close else f" ({kind}s: {known})"))


def _place(world: "NavWorld", where: Any, what: str) -> tuple[float, float]:
    from .world import resolve_place

    placed = resolve_place(where, world.locations)
    if isinstance(placed, str):
        raise SimError(f"{what}: {placed}")
    return placed[0], placed[1]
