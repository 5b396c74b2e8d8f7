"""The manipulation world spec (``domain: manipulation``): load, check, bind, compile to MJCF.

Why a spec and not a hand-written MJCF file: tasks, the validator and the
prompt all need the *names* in the scene (cubes, bins, zones, arm poses), and
tasks override where things start. Keeping the scene as data means one file
feeds :meth:`TableWorld.bindings` (so ``Pick object="purple_cube"`` is
rejected before anything runs) and :meth:`TableWorld.mjcf` (a jinja2
template, ``templates/tabletop.xml.j2``), and the loader can report every
mistake with its line.

Coordinates are in metres in the *table frame*: x and y from the centre of the
table top, z up from its surface. Format (see ``specs/worlds/README.md``)::

    world: tabletop
    domain: manipulation
    table: {size: [1.0, 0.7], height: 0.4}
    gantry: {workspace: {x: [-0.38, 0.38], y: [-0.26, 0.26], z: [0.01, 0.35]},
             travel_height: 0.25, speed: 0.35, acceleration: 2.0, grip_force: 6.0}
    sizes: {small: 0.03, medium: 0.04, large: 0.05}          # cube edges
    poses: {home: [0.0, 0.0, 0.32], ready: [0.0, 0.0, 0.15]}  # tool point
    places:
      bin_red: {kind: bin, at: [0.29, 0.15], size: [0.16, 0.16], height: 0.05, capacity: 4, color: red}
      zone_a:  {kind: zone, at: [0.0, 0.2], size: [0.24, 0.1]}
      spot_1:  {kind: spot, at: [-0.15, 0.06]}
    objects:
      red_small: {color: red, size: small, at: spot_1}         # place, object (stacked) or [x, y]
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from ...errors import BtgenError, Diagnostic, error
from ...yamlspec import SpecMap, check_keys, did_you_mean
from ..base import World

# --------------------------------------------------------------------------- fixed robot geometry
#: The gripper is part of the robot, not of the world: its geometry is fixed here and
#: shared by the MJCF template, the controllers and the skills.
PAD_HALF_WIDTH = 0.012      # along x (the pad's width)
PAD_HALF_THICK = 0.005      # along y (the closing direction)
PAD_HALF_HEIGHT = 0.015     # along z; the pad is centred on the tool point
FINGER_GAP = 0.002          # inner face of a fully closed finger, from the tool axis
FINGER_TRAVEL = 0.042       # how far each finger opens
PALM_BOTTOM = 0.036         # palm underside above the tool point (clears a 5 cm cube)
MAX_OPENING = 2 * (FINGER_GAP + FINGER_TRAVEL)
#: the gap the fingertips keep above the support when grasping or releasing
CLEARANCE = 0.004

WORLD_HINT = "see the manipulation world format in specs/worlds/README.md"
NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
TOP_KEYS = ("world", "domain", "description", "table", "gantry", "sizes", "colors", "poses", "places", "objects")
TABLE_KEYS = ("size", "height")
GANTRY_KEYS = ("workspace", "travel_height", "speed", "acceleration", "grip_force")
WORKSPACE_KEYS = ("x", "y", "z")
PLACE_KINDS = ("bin", "zone", "spot")
PLACE_KEYS = {"bin": ("kind", "at", "size", "height", "capacity", "color"),
              "zone": ("kind", "at", "size", "color"),
              "spot": ("kind", "at", "radius", "color")}
OBJECT_KEYS = ("color", "size", "at")

DEFAULT_SIZES = {"small": 0.03, "medium": 0.04, "large": 0.05}
DEFAULT_COLORS = {
    "red": (0.86, 0.16, 0.14, 1.0),
    "green": (0.18, 0.66, 0.26, 1.0),
    "blue": (0.16, 0.36, 0.86, 1.0),
    "yellow": (0.96, 0.80, 0.10, 1.0),
}
#: values the tabletop palette's DetectObject enums accept
PALETTE_COLORS = ("red", "green", "blue", "yellow")
PALETTE_SIZES = ("small", "medium", "large")
NEUTRAL_RGBA = (0.55, 0.55, 0.58, 1.0)
MARKING_RGBA = (0.95, 0.95, 0.97, 1.0)
#: names with a fixed meaning in goals and poses
RESERVED = ("table", "floor", "any", "none")


@dataclass(frozen=True)
class TableSpec:
    size: tuple[float, float] = (1.0, 0.7)
    height: float = 0.4

    @property
    def half(self) -> tuple[float, float]:
        return self.size[0] / 2, self.size[1] / 2


@dataclass(frozen=True)
class GantrySpec:
    x: tuple[float, float] = (-0.38, 0.38)
    y: tuple[float, float] = (-0.26, 0.26)
    z: tuple[float, float] = (0.01, 0.35)
    travel_height: float = 0.25
    speed: float = 0.35
    acceleration: float = 2.0
    grip_force: float = 6.0

    def reachable(self, x: float, y: float, z: float | None = None, slack: float = 1e-9) -> bool:
        ok = self.x[0] - slack <= x <= self.x[1] + slack and self.y[0] - slack <= y <= self.y[1] + slack
        if z is not None:
            ok = ok and self.z[0] - slack <= z <= self.z[1] + slack
        return ok


@dataclass(frozen=True)
class PlaceSpec:
    name: str
    kind: str                      # bin | zone | spot
    x: float
    y: float
    size: tuple[float, float]      # bin: inner size; zone: extent; spot: 2 * radius
    height: float = 0.0            # bin: wall height above its floor
    capacity: int = 0              # bin: how many cubes it takes
    rgba: tuple = NEUTRAL_RGBA
    line: int | None = None

    @property
    def half(self) -> tuple[float, float]:
        return self.size[0] / 2, self.size[1] / 2

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        if self.kind == "spot":
            return math.hypot(x - self.x, y - self.y) <= self.size[0] / 2 + margin
        hx, hy = self.half
        return abs(x - self.x) <= hx + margin and abs(y - self.y) <= hy + margin


#: a bin's floor and wall thickness (metres); its rim is at BIN_FLOOR + height
BIN_FLOOR = 0.006
BIN_WALL = 0.006


@dataclass(frozen=True)
class ObjectSpec:
    name: str
    color: str
    size: str
    edge: float
    at: Any                        # a place or object name, or (x, y)
    rgba: tuple
    line: int | None = None

    @property
    def half(self) -> float:
        return self.edge / 2


@dataclass
class TableWorld(World):
    """A loaded tabletop world: table, gantry limits, poses, places and cubes."""

    name: str
    source: str | None
    description: str = ""
    table: TableSpec = field(default_factory=TableSpec)
    gantry: GantrySpec = field(default_factory=GantrySpec)
    sizes: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_SIZES))
    colors: dict[str, tuple] = field(default_factory=lambda: dict(DEFAULT_COLORS))
    poses: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    places: dict[str, PlaceSpec] = field(default_factory=dict)
    objects: dict[str, ObjectSpec] = field(default_factory=dict)

    domain = "manipulation"

    # --- names ------------------------------------------------------------------------
    def bins(self) -> list[str]:
        return [n for n, p in self.places.items() if p.kind == "bin"]

    def zones(self) -> list[str]:
        return [n for n, p in self.places.items() if p.kind == "zone"]

    def spots(self) -> list[str]:
        return [n for n, p in self.places.items() if p.kind == "spot"]

    def bindings(self) -> dict[str, list[str]]:
        """``object``: cubes; ``place``: bins, zones, spots and cubes (a cube is a place to stack on,
        and IsObjectOn's target may be one); ``arm_pose``: named poses, then anything to hover over."""
        objects = list(self.objects)
        places = list(self.places) + objects
        return {"object": objects, "place": places, "arm_pose": list(self.poses) + places}

    # --- compilation --------------------------------------------------------------------
    def mjcf(self, initial: Mapping[str, Any] | None = None) -> str:
        from .layout import resolve_layout

        return self.render_mjcf(resolve_layout(self, initial))

    def render_mjcf(self, layout) -> str:
        from .scene_xml import render_scene

        return render_scene(self, layout)

    def simulation(self, initial: Mapping[str, Any] | None = None, faults: Sequence[Mapping[str, Any]] = (),
                   seed: int = 0):
        from .simulation import TableSimulation

        return TableSimulation(self, initial, faults, seed)


# --------------------------------------------------------------------------- loading
class _Checker:
    """Collects every problem of one file, each with its line."""

    def __init__(self, source: str | None):
        self.source = source
        self.problems: list[Diagnostic] = []

    def add(self, code: str, message: str, line: int | None, hint: str | None = None) -> None:
        self.problems.append(error(code, message, file=self.source, line=line, hint=hint or WORLD_HINT))

    def keys(self, mapping: Any, allowed, required=(), what: str = "") -> bool:
        found = check_keys(mapping, allowed=allowed, required=required, what=what, source=self.source)
        self.problems.extend(found)
        return isinstance(mapping, dict)

    def number(self, value: Any, what: str, line: int | None, *, positive: bool = False,
               low: float | None = None) -> float | None:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.add("P006", f"{what} must be a number, got {value!r}", line)
            return None
        if positive and value <= 0:
            self.add("P006", f"{what} must be positive, got {value!r}", line)
            return None
        if low is not None and value < low:
            self.add("P006", f"{what} must be at least {low}, got {value!r}", line)
            return None
        return float(value)

    def vector(self, value: Any, n: int, what: str, line: int | None, *, positive: bool = False):
        line = getattr(value, "line", None) or line
        if not isinstance(value, list) or len(value) != n:
            self.add("P006", f"{what} must be a list of {n} numbers, got {value!r}", line)
            return None
        numbers = [self.number(v, what, line, positive=positive) for v in value]
        return None if any(v is None for v in numbers) else tuple(numbers)

    def name(self, name: Any, what: str, line: int | None) -> bool:
        if not isinstance(name, str) or not NAME_RE.match(name):
            self.add("P006", f"{what} name {name!r} must be letters, digits and '_' (not starting with a digit)",
                     line)
            return False
        if name in RESERVED:
            self.add("P006", f"{what} name {name!r} is reserved ({', '.join(RESERVED)})", line)
            return False
        return True


def _line(mapping: Any, key: str) -> int | None:
    if isinstance(mapping, SpecMap):
        return mapping.line_of(key)
    return getattr(mapping, "line", None)


def load(data: SpecMap, source: str) -> TableWorld:
    """Check a parsed manipulation world and build it; all problems are raised together."""
    check = _Checker(source)
    check.keys(data, TOP_KEYS, ("world", "domain", "places", "objects"), "manipulation world")
    name = data.get("world")
    if name is not None and not (isinstance(name, str) and NAME_RE.match(name)):
        check.add("P006", f"world name {name!r} must be letters, digits and '_'", _line(data, "world"))
    world = TableWorld(str(name or Path(source).stem), source, str(data.get("description", "") or "").strip())

    world.table = _table(data.get("table"), check, _line(data, "table"))
    world.gantry = _gantry(data.get("gantry"), check, _line(data, "gantry"))
    world.sizes = _named_numbers(data.get("sizes"), DEFAULT_SIZES, "sizes", check, _line(data, "sizes"))
    world.colors = _colors(data.get("colors"), check, _line(data, "colors"))
    world.poses = _poses(data.get("poses"), world.gantry, check, _line(data, "poses"))
    world.places = _places(data.get("places"), world, check, _line(data, "places"))
    world.objects = _objects(data.get("objects"), world, check, _line(data, "objects"))

    seen: dict[str, str] = {}
    for kind, names in (("pose", world.poses), ("place", world.places), ("object", world.objects)):
        for item in names:
            if item in seen:
                check.add("P003", f"{kind} {item!r} has the name of a {seen[item]}; names must be distinct",
                          _line(data.get(kind + "s") or data, item))
            seen[item] = kind
    _check_geometry(world, check)
    if check.problems:
        raise BtgenError(*check.problems)
    return world


def _table(raw: Any, check: _Checker, line: int | None) -> TableSpec:
    if raw is None:
        return TableSpec()
    if not check.keys(raw, TABLE_KEYS, (), "table"):
        return TableSpec()
    size = check.vector(raw.get("size", [1.0, 0.7]), 2, "table size", _line(raw, "size"), positive=True)
    height = check.number(raw.get("height", 0.4), "table height", _line(raw, "height"), positive=True)
    return TableSpec(size or (1.0, 0.7), height or 0.4)


def _gantry(raw: Any, check: _Checker, line: int | None) -> GantrySpec:
    default = GantrySpec()
    if raw is None:
        return default
    if not check.keys(raw, GANTRY_KEYS, (), "gantry"):
        return default
    ranges = {"x": default.x, "y": default.y, "z": default.z}
    workspace = raw.get("workspace")
    if workspace is not None and check.keys(workspace, WORKSPACE_KEYS, (), "gantry workspace"):
        for axis in WORKSPACE_KEYS:
            if axis in workspace:
                pair = check.vector(workspace[axis], 2, f"workspace {axis}", _line(workspace, axis))
                if pair is not None and pair[0] >= pair[1]:
                    check.add("P006", f"workspace {axis} range {list(pair)} must be [low, high]",
                              _line(workspace, axis))
                elif pair is not None:
                    ranges[axis] = pair
    if ranges["z"][0] < PAD_HALF_HEIGHT * 0.5:
        check.add("P006", f"workspace z must start at {PAD_HALF_HEIGHT * 0.5} or higher: the fingertips "
                          "reach below the tool point", _line(workspace, "z") if workspace else line)
    values = {}
    for key, positive in (("travel_height", True), ("speed", True), ("acceleration", True), ("grip_force", True)):
        if key in raw:
            values[key] = check.number(raw[key], f"gantry {key}", _line(raw, key), positive=positive)
    values = {k: v for k, v in values.items() if v is not None}
    spec = GantrySpec(ranges["x"], ranges["y"], ranges["z"], **values)
    if not spec.z[0] <= spec.travel_height <= spec.z[1]:
        check.add("P006", f"travel_height {spec.travel_height} is outside the workspace z range {list(spec.z)}",
                  _line(raw, "travel_height"))
    return spec


def _named_numbers(raw: Any, default: dict, what: str, check: _Checker, line: int | None) -> dict:
    if raw is None:
        return dict(default)
    if not isinstance(raw, dict):
        check.add("P006", f"{what} must be a mapping of name to number", line)
        return dict(default)
    out = dict(default)
    for key, value in raw.items():
        if check.name(key, "size", _line(raw, key)):
            number = check.number(value, f"size {key}", _line(raw, key), positive=True)
            if number is not None:
                if number > MAX_OPENING - 0.02:
                    check.add("P006", f"size {key} ({number} m) is too wide for the gripper "
                                      f"(at most {MAX_OPENING - 0.02:.3f} m)", _line(raw, key))
                out[key] = number
    return out


def _colors(raw: Any, check: _Checker, line: int | None) -> dict:
    out = dict(DEFAULT_COLORS)
    if raw is None:
        return out
    if not isinstance(raw, dict):
        check.add("P006", "colors must be a mapping of colour name to [r, g, b] or [r, g, b, a]", line)
        return out
    for key, value in raw.items():
        if not check.name(key, "colour", _line(raw, key)):
            continue
        n = len(value) if isinstance(value, list) else 0
        rgba = check.vector(value, 4 if n == 4 else 3, f"colour {key}", _line(raw, key))
        if rgba is not None:
            if any(not 0 <= c <= 1 for c in rgba):
                check.add("P006", f"colour {key} components must lie in [0, 1]", _line(raw, key))
            else:
                out[key] = tuple(rgba) + ((1.0,) if len(rgba) == 3 else ())
    return out


def _poses(raw: Any, gantry: GantrySpec, check: _Checker, line: int | None) -> dict:
    if raw is None:
        raw = {"home": [0.0, 0.0, min(0.32, gantry.z[1])], "ready": [0.0, 0.0, min(0.15, gantry.z[1])]}
    if not isinstance(raw, dict):
        check.add("P006", "poses must be a mapping of pose name to [x, y, z]", line)
        return {}
    out = {}
    for key, value in raw.items():
        here = _line(raw, key)
        if not check.name(key, "pose", here):
            continue
        xyz = check.vector(value, 3, f"pose {key}", here)
        if xyz is None:
            continue
        if not gantry.reachable(*xyz):
            check.add("P006", f"pose {key} {list(xyz)} is outside the gantry workspace "
                              f"x {list(gantry.x)}, y {list(gantry.y)}, z {list(gantry.z)}", here)
            continue
        out[key] = xyz
    if "home" not in out and not check.problems:
        check.add("P007", "poses need a 'home' pose (where the gantry starts)", line)
    return out


def _rgba(raw_color: Any, world: TableWorld, check: _Checker, line: int | None, default=NEUTRAL_RGBA):
    if raw_color is None:
        return default
    if raw_color not in world.colors:
        check.add("P006", f"unknown colour {raw_color!r}", line,
                  hint=did_you_mean(str(raw_color), list(world.colors)) or
                  f"colours: {', '.join(world.colors)} (add more under colors:)")
        return default
    return world.colors[raw_color]


def _places(raw: Any, world: TableWorld, check: _Checker, line: int | None) -> dict:
    if not isinstance(raw, dict):
        if raw is not None:
            check.add("P006", "places must be a mapping of place name to spec", line)
        return {}
    out = {}
    for name, spec in raw.items():
        here = _line(raw, name)
        if not check.name(name, "place", here):
            continue
        if not isinstance(spec, dict):
            check.add("P006", f"place {name!r} must be a mapping with a kind and an 'at'", here)
            continue
        kind = spec.get("kind")
        if kind not in PLACE_KINDS:
            check.add("P006" if "kind" in spec else "P007",
                      f"place {name!r} needs kind: one of {', '.join(PLACE_KINDS)}", _line(spec, "kind"))
            continue
        check.keys(spec, PLACE_KEYS[kind], ("kind", "at"), f"{kind} {name!r}")
        at = check.vector(spec.get("at"), 2, f"{kind} {name!r} at", _line(spec, "at")) if "at" in spec else None
        rgba = _rgba(spec.get("color"), world, check, _line(spec, "color"),
                     NEUTRAL_RGBA if kind == "bin" else MARKING_RGBA)
        if at is None:
            continue
        if kind == "bin":
            size = check.vector(spec.get("size", [0.16, 0.16]), 2, f"bin {name!r} size", _line(spec, "size"),
                                positive=True)
            height = check.number(spec.get("height", 0.05), f"bin {name!r} height", _line(spec, "height"),
                                  positive=True)
            capacity = spec.get("capacity", 4)
            if isinstance(capacity, bool) or not isinstance(capacity, int) or capacity < 1:
                check.add("P006", f"bin {name!r} capacity must be a positive integer, got {capacity!r}",
                          _line(spec, "capacity"))
                capacity = None
            if size is None or height is None or capacity is None:
                continue
            out[name] = PlaceSpec(name, kind, at[0], at[1], size, height, capacity, rgba, here)
        elif kind == "zone":
            size = check.vector(spec.get("size", [0.1, 0.1]), 2, f"zone {name!r} size", _line(spec, "size"),
                                positive=True)
            if size is not None:
                out[name] = PlaceSpec(name, kind, at[0], at[1], size, rgba=rgba, line=here)
        else:
            radius = check.number(spec.get("radius", 0.03), f"spot {name!r} radius", _line(spec, "radius"),
                                  positive=True)
            if radius is not None:
                out[name] = PlaceSpec(name, kind, at[0], at[1], (2 * radius, 2 * radius), rgba=rgba, line=here)
    return out


def _objects(raw: Any, world: TableWorld, check: _Checker, line: int | None) -> dict:
    if not isinstance(raw, dict):
        if raw is not None:
            check.add("P006", "objects must be a mapping of object name to spec", line)
        return {}
    out = {}
    for name, spec in raw.items():
        here = _line(raw, name)
        if not check.name(name, "object", here):
            continue
        if not check.keys(spec, OBJECT_KEYS, ("color", "size", "at"), f"object {name!r}"):
            continue
        color, size = spec.get("color"), spec.get("size")
        rgba = _rgba(color, world, check, _line(spec, "color"))
        if color is not None and color not in world.colors:
            continue
        if size not in world.sizes:
            if "size" in spec:
                check.add("P006", f"object {name!r}: unknown size {size!r}", _line(spec, "size"),
                          hint=f"sizes: {', '.join(world.sizes)}")
            continue
        at = spec.get("at")
        if isinstance(at, list):
            at = check.vector(at, 2, f"object {name!r} at", _line(spec, "at"))
            if at is None:
                continue
        elif not isinstance(at, str):
            if "at" in spec:
                check.add("P006", f"object {name!r}: at must be a place name, an object name or [x, y]",
                          _line(spec, "at"))
            continue
        out[name] = ObjectSpec(name, str(color), str(size), world.sizes[size], at, rgba, here)
    for name, obj in out.items():
        if isinstance(obj.at, str) and obj.at not in world.places and obj.at not in out:
            check.add("P006", f"object {name!r}: at {obj.at!r} is neither a place nor an object", obj.line,
                      hint=did_you_mean(obj.at, list(world.places) + list(out)))
    return out


def _check_geometry(world: TableWorld, check: _Checker) -> None:
    """Places must lie on the table and not overlap; the default layout must be physical."""
    hx, hy = world.table.half
    for place in world.places.values():
        px, py = place.half
        if place.kind == "bin":
            px, py = px + BIN_WALL, py + BIN_WALL
        if abs(place.x) + px > hx + 1e-9 or abs(place.y) + py > hy + 1e-9:
            check.add("P006", f"{place.kind} {place.name!r} does not lie on the table "
                              f"(x within ±{hx}, y within ±{hy})", place.line)
    bins = [world.places[b] for b in world.bins()]
    for i, a in enumerate(bins):
        for b in bins[i + 1:]:
            if abs(a.x - b.x) < a.half[0] + b.half[0] + 2 * BIN_WALL and \
                    abs(a.y - b.y) < a.half[1] + b.half[1] + 2 * BIN_WALL:
                check.add("P006", f"bins {a.name!r} and {b.name!r} overlap", b.line)
    if check.problems:
        return   # the layout check needs a sound world
    from .layout import LayoutError, resolve_layout

    try:
        resolve_layout(world, None)
    except LayoutError as exc:
        obj = world.objects.get(exc.subject or "")
        check.add("P006", f"default layout: {exc}", obj.line if obj else None)
