"""Run a tree on a task: every scenario of the task, one verdict.

A task with ``variants`` is solved only by a tree that succeeds in each of
them (the door open and the door jammed, say), which is what makes a fallback's
first branch and its alternative both matter.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..sim.episode import EpisodeResult, run_episode
from ..sim.task import Task


@dataclass
class TaskOutcome:
    task: str
    success: bool
    episodes: list[EpisodeResult] = field(default_factory=list)
    scenarios: list[str] = field(default_factory=list)

    @property
    def failed_scenarios(self) -> list[str]:
        return [name for name, episode in zip(self.scenarios, self.episodes) if not episode.success]

    def to_json(self) -> dict:
        return {"task": self.task, "success": self.success, "scenarios": self.scenarios,
                "episodes": [e.to_json() for e in self.episodes]}


def run_task(tree_text: str, task: Task, seed: int = 0, *, stop_on_failure: bool = False,
             repairer_factory=None, **episode_options) -> TaskOutcome:
    """Every scenario of ``task``; ``repairer_factory()`` gives each episode a fresh runtime validator."""
    outcome = TaskOutcome(task.id, True)
    for scenario in task.scenarios():
        repairer = repairer_factory() if repairer_factory is not None else None
        episode = run_episode(tree_text, task, seed, scenario=scenario, repairer=repairer, **episode_options)
        outcome.episodes.append(episode)
        outcome.scenarios.append(scenario["name"])
        if not episode.success:
            outcome.success = False
            if stop_on_failure:
                break
    return outcome
