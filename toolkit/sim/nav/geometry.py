"""Planar geometry shared by the world loader, the costmap, perception and the MJCF template.

Every obstacle of a navigation world (wall, shelf, door leaf, corridor
blocker) is an oriented rectangle, so one exact point-to-rectangle distance
serves the planner's inflation, the sensors' line-of-sight test and the
blocked-path check alike; nothing is rasterised twice in different ways.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Rect:
    """A rectangle with centre ``(cx, cy)``, half sizes ``(hx, hy)`` and heading ``yaw`` (radians)."""

    cx: float
    cy: float
    hx: float
    hy: float
    yaw: float = 0.0

    @classmethod
    def from_segment(cls, start, end, thickness: float) -> "Rect":
        """A wall of ``thickness`` centred on the segment ``start``-``end``."""
        (x0, y0), (x1, y1) = start, end
        length = math.hypot(x1 - x0, y1 - y0)
        return cls((x0 + x1) / 2, (y0 + y1) / 2, length / 2, thickness / 2, math.atan2(y1 - y0, x1 - x0))

    @classmethod
    def from_corners(cls, a, b) -> "Rect":
        """An axis-aligned rectangle spanned by two opposite corners."""
        (x0, y0), (x1, y1) = a, b
        return cls((x0 + x1) / 2, (y0 + y1) / 2, abs(x1 - x0) / 2, abs(y1 - y0) / 2, 0.0)

    def local(self, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = xs - self.cx, ys - self.cy
        return c * dx + s * dy, -s * dx + c * dy

    def distance(self, xs, ys) -> np.ndarray:
        """Euclidean distance from each point to the rectangle (0 inside)."""
        lx, ly = self.local(np.asarray(xs, float), np.asarray(ys, float))
        ex = np.maximum(np.abs(lx) - self.hx, 0.0)
        ey = np.maximum(np.abs(ly) - self.hy, 0.0)
        return np.hypot(ex, ey)

    def contains(self, xs, ys, pad: float = 0.0) -> np.ndarray:
        lx, ly = self.local(np.asarray(xs, float), np.asarray(ys, float))
        return (np.abs(lx) <= self.hx + pad) & (np.abs(ly) <= self.hy + pad)

    def nearest_point(self, x: float, y: float) -> tuple[float, float]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        lx, ly = self.local(np.array(x, float), np.array(y, float))
        lx = float(np.clip(lx, -self.hx, self.hx))
        ly = float(np.clip(ly, -self.hy, self.hy))
        return self.cx + c * lx - s * ly, self.cy + s * lx + c * ly

    def corners(self) -> list[tuple[float, float]]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        out = []
        for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
            lx, ly = sx * self.hx, sy * self.hy
            out.append((self.cx + c * lx - s * ly, self.cy + s * lx + c * ly))
        return out

    def moved(self, dx: float, dy: float) -> "Rect":
        return Rect(self.cx + dx, self.cy + dy, self.hx, self.hy, self.yaw)


def min_distance(rects, xs, ys) -> np.ndarray:
    """Distance from each point to the nearest of ``rects`` (inf when there are none)."""
    out = np.full(np.shape(xs), np.inf)
    for rect in rects:
        np.minimum(out, rect.distance(xs, ys), out=out)
    return out


def segment_clear(rects, start, end, step: float = 0.05, ignore_end: float = 0.0) -> bool:
    """True when the segment from ``start`` to ``end`` crosses none of ``rects``.

    ``ignore_end`` leaves out the last metres, so a sensor ray aimed at a
    point on an obstacle's face is not blocked by that face itself.
    """
    (x0, y0), (x1, y1) = start, end
    length = math.hypot(x1 - x0, y1 - y0)
    usable = length - ignore_end
    if usable <= 0 or not rects:
        return True
    count = max(2, int(usable / step) + 1)
    t = np.linspace(0.0, usable / length, count)
    xs, ys = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
    for rect in rects:
        if rect.contains(xs, ys).any():
            return False
    return True


def wrap_angle(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


class RectSet:
    """Many rectangles tested at once (the sensors' line-of-sight blockers)."""

    def __init__(self, rects):
        rects = list(rects)
        self.rects = rects
        self.cx = np.array([r.cx for r in rects])[:, None]
        self.cy = np.array([r.cy for r in rects])[:, None]
        self.c = np.cos([r.yaw for r in rects])[:, None]
        self.s = np.sin([r.yaw for r in rects])[:, None]
        self.hx = np.array([r.hx for r in rects])[:, None]
        self.hy = np.array([r.hy for r in rects])[:, None]

    def __len__(self) -> int:
        return len(self.rects)

    def hit(self, xs: np.ndarray, ys: np.ndarray) -> bool:
        """True when any point lies inside any rectangle."""
        if not self.rects:
            return False
        dx, dy = xs[None, :] - self.cx, ys[None, :] - self.cy
        lx = self.c * dx + self.s * dy
        ly = -self.s * dx + self.c * dy
        return bool(((np.abs(lx) <= self.hx) & (np.abs(ly) <= self.hy)).any())

    def ray_clear(self, start, end, step: float = 0.05, extra: "RectSet | None" = None) -> bool:
        (x0, y0), (x1, y1) = start, end
        length = math.hypot(x1 - x0, y1 - y0)
        count = max(2, int(length / step) + 1)
        t = np.linspace(0.0, 1.0, count)
        xs, ys = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
        if self.hit(xs, ys):
            return False
        return extra is None or not extra.hit(xs, ys)
