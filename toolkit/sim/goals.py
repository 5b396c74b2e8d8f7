"""Goal predicates over the final physical state, composed with all / any / not.

A leaf is ``{predicate: args}``; the simulation of the task's domain decides
it (:meth:`~.base.Simulation.check`). Every leaf's outcome is reported, so a
failed episode says which part of the goal did not hold.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .base import Simulation


@dataclass
class GoalResult:
    ok: bool
    #: one entry per predicate evaluated: {"predicate", "args", "ok"}
    predicates: list[dict] = field(default_factory=list)


def evaluate_goal(goal: Any, sim: Simulation) -> GoalResult:
    report: list[dict] = []

    def walk(node: Any) -> bool:
        (key, value), = node.items()
        if key == "all":
            results = [walk(item) for item in value]   # evaluate every part, for the report
            return all(results)
        if key == "any":
            results = [walk(item) for item in value]
            return any(results)
        if key == "not":
            return not walk(value)
        ok = bool(sim.check(key, value))
        report.append({"predicate": key, "args": value, "ok": ok})
        return ok

    return GoalResult(walk(goal), report)
