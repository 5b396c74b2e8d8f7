"""The occupancy grid the planner searches, and what the robot has learned about the world.

Like Nav2's global costmap it has layers. The *static* layer is the map:
walls and shelves, known from the start. Doors are drawn in the map as
doorways, so the robot does not know whether a door is shut until it sees it
(within ``sensor_range`` and in line of sight), asks ``IsDoorOpen``, or fails
to open it; a corridor blocker is likewise unknown until seen. What is seen
goes into the *obstacle* layer, which ``ClearEntireCostmap`` empties (the
sensors then immediately re-mark what is still in view, as Nav2's do on their
next update). That is what makes the fallbacks of a tree matter: the short
way through a closed door is planned first, and only a tree that reacts to
the failure finds the other way.

Each cell stores the exact distance from its centre to the nearest known
obstacle (no rasterisation error at doorways). Cells closer than the robot's
radius plus a margin are *lethal*; the next half metre costs extra, so paths
keep to the middle of aisles as Nav2's inflation layer makes them do.
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import min_distance

#: beyond the lethal radius, the band of extra cost (m) and its peak factor
SOFT_BAND = 0.45
SOFT_WEIGHT = 4.0


class Costmap:
    def __init__(self, world):
        self.world = world
        self.res = world.resolution
        width, depth = world.size
        self.nx = max(1, int(math.ceil(width / self.res - 1e-9)))
        self.ny = max(1, int(math.ceil(depth / self.res - 1e-9)))
        jj, ii = np.mgrid[0:self.ny, 0:self.nx]
        self.cx = ((ii + 0.5) * self.res).ravel()
        self.cy = ((jj + 0.5) * self.res).ravel()
        self.lethal_radius = world.robot.lethal_radius
        self.static = min_distance(world.static_rects(), self.cx, self.cy)
        self.door_layers = {name: door.rect.distance(self.cx, self.cy) for name, door in world.doors.items()}
        self.corridor_layers = {name: c.rect.distance(self.cx, self.cy) for name, c in world.corridors.items()}
        #: learned obstacles: door names known to be closed, corridors seen blocked
        self.closed_doors: set[str] = set()
        self.blocked_corridors: set[str] = set()
        self.version = 0
        self._rebuild()

    # --- layers ----------------------------------------------------------------------
    def _rebuild(self) -> None:
        dist = self.static.copy()
        for name in sorted(self.closed_doors):
            np.minimum(dist, self.door_layers[name], out=dist)
        for name in sorted(self.blocked_corridors):
            np.minimum(dist, self.corridor_layers[name], out=dist)
        self.dist = dist
        self.lethal = dist < self.lethal_radius
        band = np.clip((self.lethal_radius + SOFT_BAND - dist) / SOFT_BAND, 0.0, 1.0)
        factor = 1.0 + SOFT_WEIGHT * band * band
        factor[self.lethal] = math.inf
        self.factor = factor.tolist()
        self.version += 1

    def learn_door(self, name: str, closed: bool) -> bool:
        """Record a door's observed state; True if the map changed."""
        if closed == (name in self.closed_doors):
            return False
        (self.closed_doors.add if closed else self.closed_doors.discard)(name)
        self._rebuild()
        return True

    def learn_blocked(self, corridor: str) -> bool:
        if corridor in self.blocked_corridors:
            return False
        self.blocked_corridors.add(corridor)
        self._rebuild()
        return True

    def clear(self) -> None:
        """ClearEntireCostmap: forget every learned obstacle (the static map stays)."""
        if self.closed_doors or self.blocked_corridors:
            self.closed_doors.clear()
            self.blocked_corridors.clear()
            self._rebuild()

    # --- lookups ---------------------------------------------------------------------
    def index(self, x: float, y: float) -> int | None:
        i, j = int(math.floor(x / self.res)), int(math.floor(y / self.res))
        if 0 <= i < self.nx and 0 <= j < self.ny:
            return j * self.nx + i
        return None

    def centre(self, index: int) -> tuple[float, float]:
        return float(self.cx[index]), float(self.cy[index])

    def is_lethal(self, x: float, y: float) -> bool:
        index = self.index(x, y)
        return True if index is None else bool(self.lethal[index])

    def blocker(self, x: float, y: float) -> str:
        """What makes the point lethal, in words, for a failure message."""
        index = self.index(x, y)
        if index is None:
            return "the edge of the map"
        candidates = [(float(self.static[index]), "a wall or shelf")]
        candidates += [(float(self.door_layers[n][index]), f"door {n} is closed") for n in self.closed_doors]
        candidates += [(float(self.corridor_layers[n][index]), f"corridor {n} is blocked")
                       for n in self.blocked_corridors]
        return min(candidates)[1]

    def nearest_free(self, x: float, y: float, within: float) -> int | None:
        """The free cell nearest to a point (the robot may stand inside the inflation band)."""
        index = self.index(x, y)
        if index is not None and not self.lethal[index]:
            return index
        d2 = (self.cx - x) ** 2 + (self.cy - y) ** 2
        d2 = np.where(self.lethal, np.inf, d2)
        best = int(np.argmin(d2))
        return best if d2[best] <= within * within else None
