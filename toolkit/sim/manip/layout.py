"""Where every cube starts: the world's defaults, a task's ``initial`` overrides, spawn-time faults.

Why resolve positions before MuJoCo sees them: a task says "red_small starts
in bin_red" or "on green_medium"; turning that into coordinates needs the
place geometry (bin slots, free room in a zone, the top of the cube below),
and a bad layout (two cubes in one spot, a cube inside a bin wall) must be a
clear error, not an exploding simulation. Faults that change the start
(``object_missing``, ``object_displaced``) are applied here too, so nothing is
ever teleported once physics runs.

``initial`` keys (all optional)::

    objects: [red_small, blue_large]           # only these exist (a list), or
    objects: {red_small: spot_2, blue_large: null}   # only these, with positions
    positions: {green_medium: red_small, yellow_small: [0.1, -0.05]}
    absent: [red_large]                        # these do not exist
    arm: ready                                 # start pose name or [x, y, z]

A position is a place name (bin: a free slot on its floor; zone: free room
in it; spot: its point), an object name (stacked on it) or ``[x, y]`` on the
table top.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping

from ..base import SimError
from .world import BIN_FLOOR, BIN_WALL, PlaceSpec, TableWorld

INITIAL_KEYS = ("objects", "positions", "absent", "arm")
#: the gap kept between footprints of cubes standing on the table
FOOTPRINT_MARGIN = 0.006
ZONE_STEP = 0.065


class LayoutError(SimError):
    """An initial state that cannot be built; ``subject`` names the object concerned."""

    def __init__(self, message: str, subject: str | None = None):
        super().__init__(message)
        self.subject = subject


@dataclass
class Layout:
    """Start poses in the table frame: cube centres, the gantry tool point, who is absent."""

    positions: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    arm: tuple[float, float, float] = (0.0, 0.0, 0.3)
    absent: list[str] = field(default_factory=list)
    #: what each cube starts on: another cube, a bin, a zone, a spot or "table"
    support: dict[str, str] = field(default_factory=dict)

    def present(self) -> list[str]:
        return list(self.positions)


# --------------------------------------------------------------------------- place geometry
def bin_slots(place: PlaceSpec) -> list[tuple[float, float]]:
    """Cube centres (x, y) of a bin's ``capacity`` slots, in a fixed order."""
    k = max(1, math.ceil(math.sqrt(place.capacity)))
    (sx, sy), slots = place.size, []
    for j in range(k):
        for i in range(k):
            slots.append((place.x - sx / 2 + (i + 0.5) * sx / k, place.y - sy / 2 + (j + 0.5) * sy / k))
    return slots[:place.capacity]


def zone_candidates(place: PlaceSpec, half: float) -> list[tuple[float, float]]:
    """Points of a zone where a cube of half-edge ``half`` fits, nearest the centre first."""
    hx, hy = place.half[0] - half, place.half[1] - half
    if hx < 0 or hy < 0:
        return []
    nx, ny = int(hx // ZONE_STEP), int(hy // ZONE_STEP)
    points = [(place.x + i * ZONE_STEP, place.y + j * ZONE_STEP)
              for i in range(-nx, nx + 1) for j in range(-ny, ny + 1)]
    return sorted(points, key=lambda p: (round(math.hypot(p[0] - place.x, p[1] - place.y), 9), p[1], p[0]))


def footprints_clear(x: float, y: float, half: float, others: Iterable[tuple[float, float, float]],
                     margin: float = FOOTPRINT_MARGIN) -> bool:
    """True when a square footprint at (x, y) keeps ``margin`` from each (x, y, half) footprint."""
    return all(abs(x - ox) >= half + oh + margin or abs(y - oy) >= half + oh + margin for ox, oy, oh in others)


def clear_of_bins(world: TableWorld, x: float, y: float, half: float, margin: float = 0.003) -> str | None:
    """The bin whose walls a table-standing footprint would cut into, or None."""
    for name in world.bins():
        b = world.places[name]
        if abs(x - b.x) < b.half[0] + BIN_WALL + half + margin and abs(y - b.y) < b.half[1] + BIN_WALL + half + margin:
            return name
    return None


# --------------------------------------------------------------------------- resolution
def _names(value: Any, what: str, world: TableWorld) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise LayoutError(f"initial {what} must be a list of object names")
    for name in value:
        _known(name, world, f"initial {what}")
    return list(value)


def _known(name: str, world: TableWorld, where: str) -> None:
    if name not in world.objects:
        from ...yamlspec import did_you_mean

        hint = did_you_mean(name, list(world.objects))
        raise LayoutError(f"{where}: unknown object {name!r}" + (f" ({hint})" if hint else "")
                          + f"; objects: {', '.join(world.objects)}", name)


def _position_spec(value: Any, name: str, world: TableWorld) -> Any:
    if isinstance(value, str):
        if value not in world.places and value not in world.objects:
            raise LayoutError(f"initial position of {name!r}: {value!r} is neither a place nor an object", name)
        if value == name:
            raise LayoutError(f"initial position of {name!r}: a cube cannot stand on itself", name)
        return value
    if isinstance(value, (list, tuple)) and len(value) == 2 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value):
        return (float(value[0]), float(value[1]))
    raise LayoutError(f"initial position of {name!r} must be a place name, an object name or [x, y], "
                      f"got {value!r}", name)


def resolve_layout(world: TableWorld, initial: Mapping[str, Any] | None = None,
                   missing: Iterable[str] = ()) -> Layout:
    """Start poses for ``initial`` (see the module docstring); ``missing`` cubes are removed."""
    initial = dict(initial or {})
    unknown = [k for k in initial if k not in INITIAL_KEYS]
    if unknown:
        raise LayoutError(f"unknown initial key {unknown[0]!r}; manipulation worlds accept "
                          f"{', '.join(INITIAL_KEYS)}")
    wanted: dict[str, Any] = {name: obj.at for name, obj in world.objects.items()}
    objects = initial.get("objects")
    if objects is not None:
        if isinstance(objects, Mapping):
            for name in objects:
                _known(name, world, "initial objects")
            wanted = {name: (wanted[name] if objects[name] is None else _position_spec(objects[name], name, world))
                      for name in world.objects if name in objects}
        else:
            keep = _names(objects, "objects", world)
            wanted = {name: wanted[name] for name in world.objects if name in keep}
    positions = initial.get("positions") or {}
    if not isinstance(positions, Mapping):
        raise LayoutError("initial positions must map object names to positions")
    for name, value in positions.items():
        _known(name, world, "initial positions")
        if name in wanted:
            wanted[name] = _position_spec(value, name, world)
    absent = set(_names(initial.get("absent") or [], "absent", world)) | set(missing)
    present = {name: at for name, at in wanted.items() if name not in absent}
    layout = Layout(absent=[n for n in world.objects if n not in present])
    layout.arm = _arm(world, initial.get("arm"))

    def effective(name: str) -> Any:
        """A cube's position spec, looking through cubes that are not there."""
        at, seen = present[name] if name in present else wanted.get(name, world.objects[name].at), {name}
        while isinstance(at, str) and at in world.objects and at not in present:
            if at in seen:
                raise LayoutError(f"initial positions of {', '.join(sorted(seen))} form a cycle", name)
            seen.add(at)
            at = wanted.get(at, world.objects[at].at)
        return at

    resolving: list[str] = []
    zone_used: dict[str, list] = {}
    bin_used: dict[str, int] = {}
    spot_used: dict[str, str] = {}
    carrier: dict[str, str] = {}   # cube -> the cube standing on it

    def table_level() -> list[tuple[float, float, float]]:
        return [(p[0], p[1], world.objects[n].half) for n, p in layout.positions.items()
                if layout.support.get(n) in ("table",) or (layout.support.get(n) in world.places
                                                           and world.places[layout.support[n]].kind != "bin")]

    def place_on_table(name: str, x: float, y: float, what: str) -> tuple[float, float, float]:
        half = world.objects[name].half
        hx, hy = world.table.half
        if abs(x) + half > hx or abs(y) + half > hy:
            raise LayoutError(f"{name!r} at {what} would not stand on the table", name)
        cut = clear_of_bins(world, x, y, half)
        if cut is not None:
            raise LayoutError(f"{name!r} at {what} would stand in the walls of {cut!r}; "
                              f"use the bin's name to start inside it", name)
        if not footprints_clear(x, y, half, table_level()):
            raise LayoutError(f"{name!r} at {what} overlaps another cube", name)
        return (x, y, half)

    def resolve(name: str) -> None:
        if name in layout.positions:
            return
        if name in resolving:
            raise LayoutError(f"initial positions of {', '.join(resolving)} form a cycle", name)
        resolving.append(name)
        half = world.objects[name].half
        at = effective(name)
        if isinstance(at, tuple):
            pose, support = place_on_table(name, at[0], at[1], f"[{at[0]}, {at[1]}]"), "table"
        elif at in world.objects:
            resolve(at)
            if at in carrier:
                raise LayoutError(f"{name!r} and {carrier[at]!r} cannot both start on {at!r}", name)
            carrier[at] = name
            bx, by, bz = layout.positions[at]
            pose, support = (bx, by, bz + world.objects[at].half + half), at
        else:
            place = world.places[at]
            support = at
            if place.kind == "bin":
                slots = bin_slots(place)
                used = bin_used.get(at, 0)
                if used >= len(slots):
                    raise LayoutError(f"bin {at!r} is full (capacity {place.capacity})", name)
                pitch = place.size[0] / max(1, math.ceil(math.sqrt(place.capacity)))
                if 2 * half > min(pitch, place.size[1]) - 0.004:
                    raise LayoutError(f"{name!r} is too large for a slot of bin {at!r}", name)
                bin_used[at] = used + 1
                sx, sy = slots[used]
                pose = (sx, sy, BIN_FLOOR + half)
            elif place.kind == "spot":
                if at in spot_used:
                    raise LayoutError(f"{name!r} and {spot_used[at]!r} cannot both start at spot {at!r}; "
                                      f"stack one on the other by naming it", name)
                spot_used[at] = name
                pose = place_on_table(name, place.x, place.y, f"spot {at!r}")
            else:
                for x, y in zone_candidates(place, half):
                    if footprints_clear(x, y, half, table_level()) and clear_of_bins(world, x, y, half) is None:
                        pose = place_on_table(name, x, y, f"zone {at!r}")
                        break
                else:
                    raise LayoutError(f"no room left for {name!r} in zone {at!r}", name)
                zone_used.setdefault(at, []).append(name)
        layout.positions[name] = pose
        layout.support[name] = support
        resolving.pop()

    for name in present:
        resolve(name)
    # keep the world's object order, whatever the resolution order was
    layout.positions = {n: layout.positions[n] for n in world.objects if n in layout.positions}
    return layout


def _arm(world: TableWorld, value: Any) -> tuple[float, float, float]:
    if value is None:
        return world.poses["home"]
    if isinstance(value, str):
        if value not in world.poses:
            raise LayoutError(f"initial arm pose {value!r} is not a named pose ({', '.join(world.poses)})")
        return world.poses[value]
    if isinstance(value, (list, tuple)) and len(value) == 3 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        xyz = tuple(float(v) for v in value)
        if not world.gantry.reachable(*xyz):
            raise LayoutError(f"initial arm position {list(xyz)} is outside the gantry workspace")
        return xyz
    raise LayoutError(f"initial arm must be a pose name or [x, y, z], got {value!r}")


def stacked_above(layout: Layout, name: str) -> list[str]:
    """The cubes standing (directly or not) on ``name`` at the start, bottom first."""
    out, current = [], name
    while True:
        above = [n for n, s in layout.support.items() if s == current]
        if not above:
            return out
        current = above[0]
        out.append(current)
