"""Navigation worlds: ``specs/worlds/*.yaml`` with ``domain: navigation``, loaded and checked.

A navigation world is a floor plan: walls, shelves, doors, named corridors, a
charging dock, named locations and waypoints, and boxes to find. This module
is the one schema for that format (the README in ``specs/worlds`` documents
it): unknown keys, malformed points, names a behavior tree could not carry,
points off the floor and locations a robot could not stand on are reported
with file and line, all at once, before anything is simulated.

The world compiles to MJCF through a jinja2 template
(``templates/world.xml.j2``), so the scene's XML stays readable on its own;
:meth:`NavWorld.bindings` names the values of the palette's world-bound port
types (``location``, ``door``, ``object``). Neither loading nor compiling
imports MuJoCo; only :meth:`NavWorld.simulation` does.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping, Sequence

from ...errors import BtgenError, Diagnostic, error
from ...yamlspec import SpecMap, check_keys, did_you_mean
from ..base import World
from .geometry import Rect, min_distance

WORLD_KEYS = ("world", "domain", "description", "size", "resolution", "timestep", "tolerance", "wall_height",
              "wall_thickness", "robot", "walls", "shelves", "doors", "corridors", "dock", "locations",
              "waypoints", "boxes")
ROBOT_KEYS = ("start", "radius", "max_speed", "max_turn_rate", "sensor_range", "detect_range", "reach", "battery")
BATTERY_KEYS = ("level", "drain_per_m", "charge_per_s")
WALL_KEYS = ("from", "to", "thickness", "height")
SHELF_KEYS = ("center", "size", "yaw", "height")
DOOR_KEYS = ("from", "to", "open", "thickness")
CORRIDOR_KEYS = ("from", "to", "description")
BOX_KEYS = ("at", "offset", "size")
NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
#: clearance the planner keeps beyond the robot's radius (metres)
INFLATION_MARGIN = 0.05
TEMPLATES = Path(__file__).resolve().parent / "templates"
FORMAT_HINT = "see the navigation world format in specs/worlds/README.md"


@dataclass(frozen=True)
class Battery:
    level: float = 1.0
    drain_per_m: float = 0.02
    charge_per_s: float = 0.1


@dataclass(frozen=True)
class Robot:
    start: str = "dock"
    radius: float = 0.25
    max_speed: float = 1.0
    max_turn_rate: float = 2.0
    sensor_range: float = 2.0
    detect_range: float = 2.5
    reach: float = 1.5
    battery: Battery = field(default_factory=Battery)

    @property
    def lethal_radius(self) -> float:
        return self.radius + INFLATION_MARGIN


@dataclass(frozen=True)
class Location:
    name: str
    x: float
    y: float
    yaw: float = 0.0
    kind: str = "location"      # dock, location or waypoint


@dataclass(frozen=True)
class Wall:
    rect: Rect
    height: float


@dataclass(frozen=True)
class Shelf:
    name: str
    rect: Rect
    height: float


@dataclass(frozen=True)
class Door:
    """A sliding door: the leaf fills the doorway when closed and slides along the wall when open."""

    name: str
    rect: Rect
    open: bool
    height: float

    @property
    def slide(self) -> tuple[float, float]:
        """Where the leaf's centre moves when the door opens (by its own width, into the wall)."""
        return 2 * self.rect.hx * math.cos(self.rect.yaw), 2 * self.rect.hx * math.sin(self.rect.yaw)


@dataclass(frozen=True)
class Corridor:
    name: str
    rect: Rect
    description: str = ""


@dataclass(frozen=True)
class Box:
    name: str
    x: float
    y: float
    size: float
    location: str | None        # the named location it was placed at, if any


class NavWorld(World):
    """A loaded navigation world (geometry and names); :meth:`simulation` runs it."""

    domain = "navigation"

    def __init__(self, name: str, source: str | None, *, description: str, size: tuple[float, float],
                 resolution: float, timestep: float, tolerance: float, robot: Robot, walls: list[Wall],
                 shelves: list[Shelf], doors: dict[str, Door], corridors: dict[str, Corridor],
                 locations: dict[str, Location], boxes: dict[str, Box]):
        super().__init__(name, source)
        self.description = description
        self.size = size
        self.resolution = resolution
        self.timestep = timestep
        self.tolerance = tolerance
        self.robot = robot
        self.walls = walls
        self.shelves = shelves
        self.doors = doors
        self.corridors = corridors
        self.locations = locations
        self.boxes = boxes

    # --- what the toolkit asks ------------------------------------------------------
    def bindings(self) -> dict[str, list[str]]:
        return {"location": list(self.locations), "door": list(self.doors), "object": list(self.boxes)}

    @property
    def dock(self) -> Location:
        return self.locations["dock"]

    def static_rects(self) -> list[Rect]:
        """Obstacles that never move: walls and shelves."""
        return [w.rect for w in self.walls] + [s.rect for s in self.shelves]

    def location(self, name: str) -> Location:
        return self.locations[name]

    def nearest_location(self, x: float, y: float, within: float | None = None) -> str | None:
        best, best_d = None, math.inf
        for loc in self.locations.values():
            d = math.hypot(loc.x - x, loc.y - y)
            if d < best_d:
                best, best_d = loc.name, d
        if within is not None and best_d > within:
            return None
        return best

    def scenario(self, initial: Mapping[str, Any] | None = None, faults: Sequence[Mapping[str, Any]] = (),
                 seed: int = 0):
        """The checked start state: ``initial`` overrides, then ``faults`` (raises SimError)."""
        from .scenario import build_scenario

        return build_scenario(self, initial, faults, seed)

    def mjcf(self, initial: Mapping[str, Any] | None = None, faults: Sequence[Mapping[str, Any]] = ()) -> str:
        return self.render_mjcf(self.scenario(initial, faults))

    def render_mjcf(self, scenario) -> str:
        """MJCF for a scenario: doors in their start state, blocked corridors filled, boxes placed."""
        return _template().render(**_template_context(self, scenario))

    def simulation(self, initial: Mapping[str, Any] | None = None, faults: Sequence[Mapping[str, Any]] = (),
                   seed: int = 0):
        from .simulation import NavSimulation

        return NavSimulation(self, self.scenario(initial, faults, seed), seed)


# --------------------------------------------------------------------------- MJCF context
@lru_cache(maxsize=1)
def _template():
    """The compiled jinja2 template (compiling takes longer than rendering, so once per process)."""
    import jinja2

    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)), autoescape=False,
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                             keep_trailing_newline=True)
    env.filters["f"] = _number
    return env.get_template("world.xml.j2")


def _number(value) -> str:
    """A number for MJCF: at most 4 decimals, no trailing zeros."""
    text = f"{float(value):.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("", "-0") else text


def _template_context(world: NavWorld, scenario) -> dict:
    width, height = world.size
    start = scenario.robot
    boxes = []
    for name, box in world.boxes.items():
        where = scenario.boxes.get(name)
        if where is None:
            continue
        x, y = where
        base = 0.0
        for shelf in world.shelves:
            if shelf.rect.contains(x, y):
                base = max(base, shelf.height)
        boxes.append({"name": name, "x": x, "y": y, "z": base + box.size / 2, "half": box.size / 2})
    doors = []
    for door in world.doors.values():
        is_open = scenario.doors_open[door.name]
        dx, dy = door.slide if is_open else (0.0, 0.0)
        doors.append({"name": door.name, "x": door.rect.cx + dx, "y": door.rect.cy + dy, "z": door.height / 2,
                      "hx": door.rect.hx, "hy": door.rect.hy, "hz": door.height / 2, "yaw": door.rect.yaw,
                      "jammed": door.name in scenario.jammed})
    blocked = [world.corridors[name] for name in scenario.blocked]
    # a top-down camera that sees the whole floor (fovy 45 degrees, 4:3 frames)
    tan = math.tan(math.radians(22.5))
    cam_z = 1.08 * max(width / 2 / (tan * 4 / 3), height / 2 / tan)
    return {
        "world": world, "width": width, "height": height, "timestep": world.timestep,
        "walls": world.walls, "shelves": world.shelves, "doors": doors, "blocked": blocked,
        "locations": list(world.locations.values()), "boxes": boxes, "robot": world.robot,
        "start": {"x": start[0], "y": start[1], "yaw": start[2]}, "cam_z": cam_z,
    }


# --------------------------------------------------------------------------- loading
class _Reader:
    """Collects every problem of one file instead of stopping at the first."""

    def __init__(self, source: str | None):
        self.source = source
        self.problems: list[Diagnostic] = []

    def fail(self, code: str, message: str, line: int | None, hint: str | None = None) -> None:
        self.problems.append(error(code, message, file=self.source, line=line, hint=hint or FORMAT_HINT))

    def keys(self, mapping: Any, allowed, what: str, required=()) -> bool:
        """Report unknown and missing keys; False when the entry cannot be read further."""
        problems = check_keys(mapping, allowed=allowed, required=required, what=what, source=self.source)
        self.problems += [replace(p, hint=FORMAT_HINT) if p.code in ("P006", "P007") else p for p in problems]
        return isinstance(mapping, dict) and not any(p.code in ("P006", "P007") for p in problems)

    def number(self, value: Any, what: str, line: int | None, *, low: float | None = None,
               high: float | None = None, positive: bool = False) -> float | None:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail("P006", f"{what} must be a number, not {value!r}", line)
            return None
        value = float(value)
        if positive and value <= 0:
            self.fail("P006", f"{what} must be positive, not {value:g}", line)
            return None
        if (low is not None and value < low) or (high is not None and value > high):
            self.fail("P006", f"{what} must be between {low:g} and {high:g}, not {value:g}", line)
            return None
        return value

    def point(self, value: Any, what: str, line: int | None, *, yaw: bool = False) -> tuple | None:
        line = getattr(value, "line", None) or line
        sizes = (2, 3) if yaw else (2,)
        shape = "[x, y] or [x, y, yaw]" if yaw else "[x, y]"
        if not isinstance(value, list) or len(value) not in sizes:
            self.fail("P006", f"{what} must be {shape} in metres{' (yaw in radians)' if yaw else ''}, not {value!r}",
                      line)
            return None
        numbers = [self.number(v, what, line) for v in value]
        if any(n is None for n in numbers):
            return None
        return tuple(numbers)

    def name(self, name: Any, what: str, line: int | None) -> bool:
        if not isinstance(name, str) or not NAME_RE.match(name):
            self.fail("P005", f"{what} name {name!r} cannot be used as a port value",
                      line, hint="use letters, digits and '_', starting with a letter")
            return False
        return True

    def mapping(self, data: Mapping, key: str, what: str) -> dict:
        value = data.get(key)
        if value is None:
            return {}
        if not isinstance(value, dict):
            self.fail("P006", f"{what} must be a mapping of names to entries", _line(data, key))
            return {}
        return value


def _line(mapping: Any, key: str | None = None) -> int | None:
    if isinstance(mapping, SpecMap):
        return mapping.line_of(key) if key is not None else mapping.line
    return getattr(mapping, "line", None)


def load(data: SpecMap, source: str) -> NavWorld:
    """Check and load a navigation world; every mistake is reported at once (BtgenError)."""
    r = _Reader(source)
    r.keys(data, WORLD_KEYS, "navigation world", required=("domain", "size", "dock"))
    if not isinstance(data, dict):
        raise BtgenError(*r.problems)
    name = data.get("world") or Path(source).stem
    if not isinstance(name, str):
        r.fail("P006", "world must be the world's name", _line(data, "world"))
        name = Path(source).stem
    description = " ".join(str(data.get("description", "")).split())
    size = r.point(data.get("size"), "size", _line(data, "size")) or (10.0, 10.0)
    if min(size) <= 0:
        r.fail("P006", "size must be two positive lengths [width, depth]", _line(data, "size"))
        size = (10.0, 10.0)
    width, depth = size
    resolution = r.number(data.get("resolution", 0.2), "resolution", _line(data, "resolution"), low=0.05,
                          high=1.0) or 0.2
    timestep = r.number(data.get("timestep", 0.01), "timestep", _line(data, "timestep"), low=0.001,
                        high=0.02) or 0.01
    tolerance = r.number(data.get("tolerance", 0.4), "tolerance", _line(data, "tolerance"), low=0.05,
                         high=2.0) or 0.4
    wall_height = r.number(data.get("wall_height", 1.0), "wall_height", _line(data, "wall_height"),
                           positive=True) or 1.0
    thickness = r.number(data.get("wall_thickness", 0.2), "wall_thickness", _line(data, "wall_thickness"),
                         positive=True) or 0.2

    def on_floor(point, what: str, line: int | None) -> bool:
        if point is None:
            return False
        x, y = point[0], point[1]
        if not (0 <= x <= width and 0 <= y <= depth):
            r.fail("P006", f"{what} ({x:g}, {y:g}) is off the {width:g} x {depth:g} m floor", line)
            return False
        return True

    robot = _robot(r, data.get("robot"), _line(data, "robot"))

    walls: list[Wall] = []
    raw_walls = data.get("walls") or []
    if not isinstance(raw_walls, list):
        r.fail("P006", "walls must be a list of {from: [x, y], to: [x, y]}", _line(data, "walls"))
        raw_walls = []
    for index, spec in enumerate(raw_walls):
        line = _line(spec) or _line(data, "walls")
        if not r.keys(spec, WALL_KEYS, f"wall #{index + 1}", required=("from", "to")):
            continue
        a = r.point(spec.get("from"), "wall from", _line(spec, "from"))
        b = r.point(spec.get("to"), "wall to", _line(spec, "to"))
        t = r.number(spec.get("thickness", thickness), "wall thickness", _line(spec, "thickness"), positive=True)
        h = r.number(spec.get("height", wall_height), "wall height", _line(spec, "height"), positive=True)
        if a is None or b is None or t is None or h is None:
            continue
        if math.hypot(b[0] - a[0], b[1] - a[1]) < 1e-6:
            r.fail("P006", "a wall needs two different end points", line)
            continue
        walls.append(Wall(Rect.from_segment(a, b, t), h))

    shelves: list[Shelf] = []
    for shelf_name, spec in r.mapping(data, "shelves", "shelves").items():
        line = _line(data["shelves"], shelf_name)
        if not r.name(shelf_name, "shelf", line) or not r.keys(spec, SHELF_KEYS, f"shelf {shelf_name!r}",
                                                               required=("center", "size")):
            continue
        center = r.point(spec.get("center"), "shelf center", _line(spec, "center"))
        dims = r.point(spec.get("size"), "shelf size", _line(spec, "size"))
        yaw = r.number(spec.get("yaw", 0.0), "shelf yaw", _line(spec, "yaw"))
        h = r.number(spec.get("height", 1.2), "shelf height", _line(spec, "height"), positive=True)
        if None in (center, dims, yaw, h) or not on_floor(center, f"shelf {shelf_name!r}", line):
            continue
        if min(dims) <= 0:
            r.fail("P006", "shelf size must be two positive lengths", _line(spec, "size"))
            continue
        shelves.append(Shelf(shelf_name, Rect(center[0], center[1], dims[0] / 2, dims[1] / 2, yaw), h))

    doors: dict[str, Door] = {}
    for door_name, spec in r.mapping(data, "doors", "doors").items():
        line = _line(data["doors"], door_name)
        if not r.name(door_name, "door", line) or not r.keys(spec, DOOR_KEYS, f"door {door_name!r}",
                                                             required=("from", "to")):
            continue
        a = r.point(spec.get("from"), "door from", _line(spec, "from"))
        b = r.point(spec.get("to"), "door to", _line(spec, "to"))
        t = r.number(spec.get("thickness", thickness / 2), "door thickness", _line(spec, "thickness"),
                     positive=True)
        is_open = spec.get("open", False)
        if not isinstance(is_open, bool):
            r.fail("P006", f"door {door_name!r}: open must be true or false", _line(spec, "open"))
            continue
        if a is None or b is None or t is None:
            continue
        if not (on_floor(a, f"door {door_name!r}", line) and on_floor(b, f"door {door_name!r}", line)):
            continue
        if math.hypot(b[0] - a[0], b[1] - a[1]) < 2 * robot.lethal_radius:
            r.fail("P006", f"door {door_name!r} is narrower than the robot needs "
                           f"({2 * robot.lethal_radius:.2f} m)", line)
            continue
        doors[door_name] = Door(door_name, Rect.from_segment(a, b, t), is_open, wall_height)

    corridors: dict[str, Corridor] = {}
    for corridor_name, spec in r.mapping(data, "corridors", "corridors").items():
        line = _line(data["corridors"], corridor_name)
        if not r.name(corridor_name, "corridor", line) or not r.keys(
                spec, CORRIDOR_KEYS, f"corridor {corridor_name!r}", required=("from", "to")):
            continue
        a = r.point(spec.get("from"), "corridor from", _line(spec, "from"))
        b = r.point(spec.get("to"), "corridor to", _line(spec, "to"))
        if not (on_floor(a, f"corridor {corridor_name!r}", line) and on_floor(b, f"corridor {corridor_name!r}",
                                                                             line)):
            continue
        if abs(a[0] - b[0]) < 0.1 or abs(a[1] - b[1]) < 0.1:
            r.fail("P006", f"corridor {corridor_name!r} must span a region: from and to are opposite corners", line)
            continue
        corridors[corridor_name] = Corridor(corridor_name, Rect.from_corners(a, b),
                                            " ".join(str(spec.get("description", "")).split()))

    locations: dict[str, Location] = {}
    seen_lines: dict[str, int | None] = {}

    def add_location(loc_name: str, value: Any, kind: str, line: int | None) -> None:
        if not r.name(loc_name, kind, line):
            return
        if loc_name in locations:
            r.fail("P003", f"{kind} {loc_name!r} is already a {locations[loc_name].kind} "
                           f"(line {seen_lines[loc_name]})", line)
            return
        point = r.point(value, f"{kind} {loc_name!r}", line, yaw=True)
        if not on_floor(point, f"{kind} {loc_name!r}", line):
            return
        locations[loc_name] = Location(loc_name, point[0], point[1], point[2] if len(point) > 2 else 0.0, kind)
        seen_lines[loc_name] = line

    if "dock" in data:
        add_location("dock", data["dock"], "dock", _line(data, "dock"))
    for kind, key in (("location", "locations"), ("waypoint", "waypoints")):
        for loc_name, value in r.mapping(data, key, key).items():
            add_location(loc_name, value, kind, _line(data[key], loc_name))

    statics = [w.rect for w in walls] + [s.rect for s in shelves]
    for loc in locations.values():
        clearance = float(min_distance(statics, loc.x, loc.y)) if statics else math.inf
        if clearance < robot.lethal_radius:
            r.fail("P006", f"{loc.kind} {loc.name!r} at ({loc.x:g}, {loc.y:g}) is {clearance:.2f} m from a wall "
                           f"or shelf; the robot needs {robot.lethal_radius:.2f} m", seen_lines[loc.name],
                   hint="move the point into free floor")
    if robot.start not in locations and "dock" in locations:
        r.fail("P006", f"robot start {robot.start!r} is not a location",
               _line(data.get("robot"), "start") if isinstance(data.get("robot"), dict) else None,
               hint=did_you_mean(robot.start, list(locations)) or f"locations: {', '.join(locations)}")

    boxes: dict[str, Box] = {}
    for box_name, spec in r.mapping(data, "boxes", "boxes").items():
        line = _line(data["boxes"], box_name)
        if not r.name(box_name, "box", line):
            continue
        if box_name in locations or box_name in doors:
            r.fail("P003", f"box {box_name!r} has the name of a location or door", line)
            continue
        if not isinstance(spec, dict):
            spec = SpecMap({"at": spec})
            spec.line, spec.key_lines = line, {}
        if not r.keys(spec, BOX_KEYS, f"box {box_name!r}", required=("at",)):
            continue
        placed = resolve_place(spec.get("at"), locations)
        if isinstance(placed, str):
            r.fail("P006", f"box {box_name!r}: {placed}", _line(spec, "at"),
                   hint=did_you_mean(str(spec.get("at")), list(locations)))
            continue
        offset = r.point(spec.get("offset", [0.0, 0.0]), "box offset", _line(spec, "offset"))
        edge = r.number(spec.get("size", 0.3), "box size", _line(spec, "size"), low=0.05, high=1.0)
        if offset is None or edge is None:
            continue
        x, y, at_name = placed[0] + offset[0], placed[1] + offset[1], placed[2]
        if on_floor((x, y), f"box {box_name!r}", line):
            boxes[box_name] = Box(box_name, x, y, edge, at_name)

    if r.problems:
        raise BtgenError(*r.problems)
    return NavWorld(name, source, description=description, size=(width, depth), resolution=resolution,
                    timestep=timestep, tolerance=tolerance, robot=robot, walls=walls, shelves=shelves,
                    doors=doors, corridors=corridors, locations=locations, boxes=boxes)


def resolve_place(value: Any, locations: Mapping[str, Location]) -> tuple[float, float, str | None] | str:
    """A location name or ``[x, y]`` as ``(x, y, name-or-None)``, or a message saying what is wrong."""
    if isinstance(value, str):
        if value not in locations:
            return f"{value!r} is not a location of this world"
        loc = locations[value]
        return loc.x, loc.y, value
    if (isinstance(value, (list, tuple)) and len(value) == 2
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        return float(value[0]), float(value[1]), None
    return f"{value!r} is neither a location name nor [x, y]"


def _robot(r: _Reader, spec: Any, line: int | None) -> Robot:
    if spec is None:
        return Robot()
    if not r.keys(spec, ROBOT_KEYS, "robot"):
        return Robot()
    default = Robot()
    values: dict[str, Any] = {}
    start = spec.get("start", default.start)
    if not isinstance(start, str):
        r.fail("P006", "robot start must be a location name", _line(spec, "start"))
        start = default.start
    values["start"] = start
    limits = {"radius": (0.05, 1.0), "max_speed": (0.05, 5.0), "max_turn_rate": (0.1, 10.0),
              "sensor_range": (0.5, 20.0), "detect_range": (0.5, 20.0), "reach": (0.2, 5.0)}
    for key, (low, high) in limits.items():
        value = r.number(spec.get(key, getattr(default, key)), f"robot {key}", _line(spec, key), low=low, high=high)
        values[key] = getattr(default, key) if value is None else value
    battery = default.battery
    raw = spec.get("battery")
    if raw is not None and r.keys(raw, BATTERY_KEYS, "robot battery"):
        level = r.number(raw.get("level", battery.level), "battery level", _line(raw, "level"), low=0, high=1)
        drain = r.number(raw.get("drain_per_m", battery.drain_per_m), "battery drain_per_m",
                         _line(raw, "drain_per_m"), low=0, high=1)
        charge = r.number(raw.get("charge_per_s", battery.charge_per_s), "battery charge_per_s",
                          _line(raw, "charge_per_s"), low=0.001, high=1)
        battery = Battery(battery.level if level is None else level, battery.drain_per_m if drain is None else drain,
                          battery.charge_per_s if charge is None else charge)
    return Robot(battery=battery, **values)


__all__ = ["NavWorld", "load", "Location", "Door", "Corridor", "Box", "Robot", "Battery"]
