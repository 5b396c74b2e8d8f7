"""Manipulation faults: what makes the easy tree wrong, applied deterministically from the seed.

Why each one is physical and not a scripted outcome: a fault that simply
forced ``Pick`` to return FAILURE would test the tree's syntax, not its
robustness. Here a slip lowers the cube's friction for that one grasp, so the
fingers really slide off it during the lift; a missing cube is not in the
MJCF; a displaced cube starts elsewhere. Only the sensor fault acts on
readings, because it models a perception error.

=========================  ===================================================
kind                       arguments
=========================  ===================================================
``grasp_slip``             ``object``; ``attempt``: n or [n, ...] (default 1):
                           the n-th grasp of that cube slips
``object_missing``         ``object``: the cube is not on the table at all
``object_displaced``       ``object``; ``distance`` (m, default 0.05) in a
                           seeded direction, or ``offset: [dx, dy]``
``sensor_false_negative``  ``calls`` (default 1); ``object`` (default: any);
                           ``sensor``: detect | visible | both (default both):
                           the first ``calls`` readings miss the cube
=========================  ===================================================
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from ..base import SimError
from .layout import Layout, LayoutError, clear_of_bins, footprints_clear, stacked_above
from .world import TableWorld

FAULT_KEYS = {
    "grasp_slip": (("object",), ("attempt",)),
    "object_missing": (("object",), ()),
    "object_displaced": (("object",), ("distance", "offset")),
    "sensor_false_negative": ((), ("object", "calls", "sensor")),
}
SENSORS = ("detect", "visible", "both")
#: sliding, torsional and rolling friction of a cube during a slipping grasp
SLIP_FRICTION = (0.001, 1e-4, 1e-5)


class FaultError(SimError):
    """A fault with an unknown kind or bad arguments."""


@dataclass
class FalseNegative:
    object: str | None
    remaining: int
    sensors: tuple[str, ...]

    def applies(self, sensor: str, obj: str | None) -> bool:
        return self.remaining > 0 and sensor in self.sensors and (self.object is None or self.object == obj)


@dataclass
class Faults:
    #: cube -> the grasp attempts (1-based) that slip
    slips: dict[str, set[int]] = field(default_factory=dict)
    missing: list[str] = field(default_factory=list)
    #: cube -> (dx, dy) given, or None for a seeded direction; with the distance
    displaced: dict[str, tuple[Any, float]] = field(default_factory=dict)
    false_negatives: list[FalseNegative] = field(default_factory=list)


def _count(value: Any, what: str, kind: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise FaultError(f"fault {kind}: {what} must be a positive integer, got {value!r}")
    return value


def parse_faults(world: TableWorld, faults: Sequence[Mapping[str, Any]] | None) -> Faults:
    """Check every fault against the world; raise :class:`FaultError` on the first mistake."""
    out = Faults()
    for index, fault in enumerate(faults or ()):
        if not isinstance(fault, Mapping) or "kind" not in fault:
            raise FaultError(f"fault #{index + 1} must be a mapping with a kind")
        kind = fault["kind"]
        if kind not in FAULT_KEYS:
            raise FaultError(f"unknown fault kind {kind!r} in a manipulation world; known kinds: "
                             f"{', '.join(FAULT_KEYS)}")
        required, optional = FAULT_KEYS[kind]
        for key in fault:
            if key != "kind" and key not in required + optional:
                raise FaultError(f"fault {kind}: unknown argument {key!r}; it takes "
                                 f"{', '.join(required + optional) or 'no arguments'}")
        for key in required:
            if key not in fault:
                raise FaultError(f"fault {kind}: missing argument {key!r}")
        obj = fault.get("object")
        if obj is not None and obj not in world.objects:
            raise FaultError(f"fault {kind}: unknown object {obj!r}; objects: {', '.join(world.objects)}")
        if kind == "grasp_slip":
            attempts = fault.get("attempt", 1)
            attempts = attempts if isinstance(attempts, list) else [attempts]
            if not attempts:
                raise FaultError("fault grasp_slip: attempt must name at least one grasp")
            out.slips.setdefault(obj, set()).update(_count(a, "attempt", kind) for a in attempts)
        elif kind == "object_missing":
            if obj not in out.missing:
                out.missing.append(obj)
        elif kind == "object_displaced":
            offset = fault.get("offset")
            if offset is not None:
                if not (isinstance(offset, list) and len(offset) == 2 and all(
                        isinstance(v, (int, float)) and not isinstance(v, bool) for v in offset)):
                    raise FaultError(f"fault object_displaced: offset must be [dx, dy], got {offset!r}")
                offset = (float(offset[0]), float(offset[1]))
            distance = fault.get("distance", 0.05)
            if isinstance(distance, bool) or not isinstance(distance, (int, float)) or not 0 < distance <= 0.5:
                raise FaultError(f"fault object_displaced: distance must be a number in (0, 0.5] m, got {distance!r}")
            out.displaced[obj] = (offset, float(distance))
        else:
            sensor = fault.get("sensor", "both")
            if sensor not in SENSORS:
                raise FaultError(f"fault sensor_false_negative: sensor must be one of {', '.join(SENSORS)}")
            sensors = ("detect", "visible") if sensor == "both" else (sensor,)
            out.false_negatives.append(FalseNegative(obj, _count(fault.get("calls", 1), "calls", kind), sensors))
    return out


def apply_displacements(world: TableWorld, layout: Layout, faults: Faults, seed: int) -> None:
    """Move each displaced cube (and what stands on it) onto the table by its offset.

    The direction of a ``distance`` offset comes from ``seed``; if that spot is
    taken or off the table, the next of 16 directions is tried, so the result
    is always the same for the same seed.
    """
    for index, (name, (offset, distance)) in enumerate(faults.displaced.items()):
        if name not in layout.positions:
            continue   # missing as well: nothing to move
        support = layout.support.get(name)
        if support in world.places and world.places[support].kind == "bin":
            raise FaultError(f"fault object_displaced: {name!r} starts inside bin {support!r}; "
                             "only cubes on the table or on other cubes can be displaced")
        carried = stacked_above(layout, name)
        moving = {name, *carried}
        x0, y0, _ = layout.positions[name]
        half = world.objects[name].half
        others = [(p[0], p[1], world.objects[n].half) for n, p in layout.positions.items()
                  if n not in moving and layout.support.get(n) not in world.objects
                  and not (layout.support.get(n) in world.places and world.places[layout.support[n]].kind == "bin")]
        hx, hy = world.table.half
        if offset is not None:
            tries = [offset]
        else:
            rng = random.Random(int(seed) * 1_000_003 + index)
            angle = rng.uniform(0.0, 2 * math.pi)
            tries = [(distance * math.cos(angle + k * math.pi / 8), distance * math.sin(angle + k * math.pi / 8))
                     for k in range(16)]
        for dx, dy in tries:
            x, y = x0 + dx, y0 + dy
            if abs(x) + half > hx or abs(y) + half > hy:
                continue
            if clear_of_bins(world, x, y, half) is not None or not footprints_clear(x, y, half, others):
                continue
            break
        else:
            raise LayoutError(f"fault object_displaced: no free place for {name!r} "
                              f"{'at that offset' if offset is not None else f'{distance} m away'}", name)
        base_z = half
        shift_z = base_z - layout.positions[name][2]
        layout.support[name] = "table"
        for moved in [name, *carried]:
            px, py, pz = layout.positions[moved]
            layout.positions[moved] = (px + (x - x0), py + (y - y0), pz + shift_z)
