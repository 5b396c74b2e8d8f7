"""Grid planners for ``ComputePathToPose``'s ``planner_id``: A* and Dijkstra over the costmap.

Both search the 8-connected costmap grid (no diagonal step past a lethal
corner) for the cheapest path, where a step costs its length times the mean
cost factor of its two cells, so both return optimal paths and differ in how
much of the map they explore: Dijkstra expands by cost alone, A* is guided
by the octile distance, which never overestimates and keeps A* optimal.

Searches run *backwards*, from the goal towards the robot. Every cell a
search has closed then knows its optimal way to the goal, so when a tree
replans every tick (``PipelineSequence`` over ``ComputePathToPose``, as Nav2's
trees do) the next plan from a cell already closed is read off the same
search tree, and a Dijkstra search that has not reached the new start simply
continues. A search is thrown away when the costmap changes (a door seen
closed, an obstacle learned, the costmap cleared). This keeps replanning
cheap without changing any answer.
"""

from __future__ import annotations

import heapq
import math

PLANNERS = ("AStar", "Dijkstra")
SQRT2 = math.sqrt(2.0)
#: how far from the robot the search may start when the robot stands in the inflation band (m)
START_ESCAPE = 0.6

_NEIGHBOURS: dict[tuple[int, int], list] = {}


def _neighbours(nx: int, ny: int) -> list:
    """Per cell: (neighbour, step length in cells, corner cell a, corner cell b) for the 8 moves."""
    key = (nx, ny)
    if key not in _NEIGHBOURS:
        table = []
        for j in range(ny):
            for i in range(nx):
                here = []
                for di in (-1, 0, 1):
                    for dj in (-1, 0, 1):
                        if di == 0 and dj == 0:
                            continue
                        a, b = i + di, j + dj
                        if not (0 <= a < nx and 0 <= b < ny):
                            continue
                        if di and dj:
                            here.append((b * nx + a, SQRT2, j * nx + a, b * nx + i))
                        else:
                            here.append((b * nx + a, 1.0, -1, -1))
                table.append(here)
        _NEIGHBOURS[key] = table
    return _NEIGHBOURS[key]


class _Search:
    """One backward search from a goal cell, resumable while the costmap version holds."""

    def __init__(self, goal: int, version: int, use_heuristic: bool, target: int, nx: int, cells: int):
        self.goal = goal
        self.version = version
        self.use_heuristic = use_heuristic
        self.target = target
        self.nx = nx
        self.g = [math.inf] * cells
        self.parent = [-1] * cells
        self.closed = bytearray(cells)
        self.g[goal] = 0.0
        self.heap = [(self._h(goal), goal)]
        self.expanded = 0

    def _h(self, cell: int) -> float:
        if not self.use_heuristic:
            return 0.0
        nx = self.nx
        dx = abs(cell % nx - self.target % nx)
        dy = abs(cell // nx - self.target // nx)
        return (max(dx, dy) + (SQRT2 - 1.0) * min(dx, dy))

    def run(self, factor: list, neighbours: list, start: int) -> None:
        g, parent, closed, heap = self.g, self.parent, self.closed, self.heap
        use_h = self.use_heuristic
        h = self._h
        push, pop = heapq.heappush, heapq.heappop
        while heap and not closed[start]:
            _, cell = pop(heap)
            if closed[cell]:
                continue
            closed[cell] = 1
            self.expanded += 1
            base = g[cell]
            f_cell = factor[cell]
            for nb, step, ca, cb in neighbours[cell]:
                if closed[nb]:
                    continue
                f_nb = factor[nb]
                if f_nb == math.inf or (ca >= 0 and (factor[ca] == math.inf or factor[cb] == math.inf)):
                    continue
                cost = base + step * 0.5 * (f_cell + f_nb)
                if cost < g[nb]:
                    g[nb] = cost
                    parent[nb] = cell
                    push(heap, (cost + h(nb) if use_h else cost, nb))


class Planner:
    """Plans on one costmap; keeps the last searches per (planner, goal cell)."""

    def __init__(self, costmap):
        self.costmap = costmap
        self.neighbours = _neighbours(costmap.nx, costmap.ny)
        self._searches: dict[tuple[str, int], _Search] = {}
        self.expanded = 0
        self.last_cost = math.inf

    def plan(self, start: tuple[float, float], goal: tuple[float, float],
             planner_id: str = "AStar") -> tuple[tuple[tuple[float, float], ...] | None, str]:
        """``(path, "")`` with the path as (x, y) points from the robot to the goal, or ``(None, why)``."""
        if planner_id not in PLANNERS:
            return None, f"unknown planner_id {planner_id!r} (use {' or '.join(PLANNERS)})"
        cm = self.costmap
        goal_cell = cm.index(*goal)
        if goal_cell is None:
            return None, "the goal is off the map"
        if cm.lethal[goal_cell]:
            return None, f"the goal is not reachable: {cm.blocker(*goal)}"
        start_cell = cm.nearest_free(start[0], start[1], START_ESCAPE)
        if start_cell is None:
            return None, "the robot is boxed in: no free cell around it"
        key = (planner_id, goal_cell)
        search = self._searches.get(key)
        use_h = planner_id == "AStar"
        if (search is None or search.version != cm.version
                or (use_h and not search.closed[start_cell] and search.target != start_cell)):
            search = _Search(goal_cell, cm.version, use_h, start_cell, cm.nx, cm.nx * cm.ny)
            self._searches[key] = search
        if not search.closed[start_cell]:
            before = search.expanded
            search.run(cm.factor, self.neighbours, start_cell)
            self.expanded += search.expanded - before
        if not search.closed[start_cell]:
            return None, "no path: every way to the goal is blocked in the costmap"
        #: the cost of the last path found (its length weighted by the cells' cost factors, in cells)
        self.last_cost = search.g[start_cell]
        cells = [start_cell]
        parent = search.parent
        while cells[-1] != goal_cell:
            cells.append(parent[cells[-1]])
        return _simplify(start, [cm.centre(c) for c in cells], goal), ""


def _simplify(start, centres: list[tuple[float, float]], goal) -> tuple[tuple[float, float], ...]:
    """Keep the robot's position, the corners of the cell path, and the exact goal point."""
    out = [(round(float(start[0]), 3), round(float(start[1]), 3))]
    first = centres[0]
    if len(centres) > 1 and math.hypot(first[0] - start[0], first[1] - start[1]) > 0.2:
        out.append((round(first[0], 3), round(first[1], 3)))   # the robot escaped the inflation band
    for k in range(1, len(centres) - 1):
        (ax, ay), (bx, by), (cx, cy) = centres[k - 1], centres[k], centres[k + 1]
        if abs((bx - ax) * (cy - by) - (by - ay) * (cx - bx)) > 1e-9:
            out.append((round(bx, 3), round(by, 3)))
    out.append((round(float(goal[0]), 3), round(float(goal[1]), 3)))
    return tuple(out)
