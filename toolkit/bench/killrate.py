"""Does a task discriminate? Run its reference tree's mutants and count how many fail."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..palette import find_palette
from ..sim.task import Task
from ..sim.world import load_world
from .mutate import Mutant, mutants
from .run import run_task


@dataclass
class KillReport:
    task: str
    killed: list[Mutant] = field(default_factory=list)
    survived: list[Mutant] = field(default_factory=list)

    @property
    def total(self) -> int:
        return len(self.killed) + len(self.survived)

    @property
    def rate(self) -> float:
        return len(self.killed) / self.total if self.total else 1.0


def kill_report(task: Task, seed: int = 0, limit_per_kind: int = 4) -> KillReport:
    palette = find_palette(task.palette).bind(load_world(task.world).bindings())
    report = KillReport(task.id)
    for mutant in mutants(task.reference_path().read_text(), palette, limit_per_kind):
        outcome = run_task(mutant.xml, task, seed, stop_on_failure=True)
        (report.survived if outcome.success else report.killed).append(mutant)
    return report
