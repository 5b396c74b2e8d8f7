"""One episode: a tree, a task and a seed in; a JSON-friendly result out.

The loop is the one a robot runs: tick the tree (``tickOnce``), then let
``tick_ms`` of physics pass, until the root returns SUCCESS or FAILURE or a
limit (simulated seconds, ticks) is hit. Physics then settles briefly and the
goal is checked on the final state. An episode *succeeds* when the root
returned SUCCESS and the goal holds; both facts are reported separately, with
the failure records of the tracing logger, the final poses and the timings.
Rendering streams frames to the video writer as they are produced.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

from ..errors import BtgenError, error
from ..execute.build import build_tree
from ..execute.errors import ExecutionError
from ..execute.status import FAILURE, SUCCESS
from ..execute.trace import Tracer
from ..palette import find_palette
from ..tree.parse import parse_document
from ..verify.validator import validate_text
from .base import SimError
from .goals import evaluate_goal
from .task import Task
from .world import load_world

SETTLE_MS = 500.0


@dataclass
class EpisodeResult:
    task: str
    seed: int
    success: bool = False
    #: why the episode ended: finished, tree_failed, tick_limit, time_limit, invalid_tree, error
    outcome: str = ""
    root_status: str | None = None
    goal_satisfied: bool = False
    goal: list[dict] = field(default_factory=list)
    ticks: int = 0
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0
    final_state: dict = field(default_factory=dict)
    failures: list[dict] = field(default_factory=list)
    #: node path -> the last status other than IDLE it reached (never ticked: absent)
    node_status: dict = field(default_factory=dict)
    diagnostics: list[dict] = field(default_factory=list)
    error: str | None = None
    #: the runtime validator's repair attempts (:class:`toolkit.verify.runtime.Repair`), when one ran
    repairs: list[dict] = field(default_factory=list)
    #: leaves the runtime validator's stall watchdog abandoned (``stall_s``)
    stalls: int = 0

    def to_json(self) -> dict:
        return asdict(self)

    def deterministic_json(self) -> dict:
        """The result without wall-clock fields: equal for equal tree, task and seed."""
        data = self.to_json()
        data.pop("wall_seconds")
        return data


class FrameSink:
    """Streams rendered frames to an .mp4/.gif writer, or keeps only the last for a .png."""

    def __init__(self, path: str | Path, fps: int = 20, width: int = 640, height: int = 480):
        import imageio.v2 as imageio

        self.path = Path(path)
        self.fps, self.width, self.height = fps, width, height
        self.still = self.path.suffix.lower() in (".png", ".jpg", ".jpeg")
        self._writer = None if self.still else imageio.get_writer(str(self.path), fps=fps)
        self._last = None
        self.frames = 0

    def add(self, frame) -> None:
        self.frames += 1
        if self.still:
            self._last = frame
        else:
            self._writer.append_data(frame)

    def close(self) -> None:
        import imageio.v2 as imageio

        if self.still and self._last is not None:
            imageio.imwrite(str(self.path), self._last)
        if self._writer is not None:
            self._writer.close()


def run_episode(tree_text: str, task: Task, seed: int = 0, *, render: str | Path | None = None,
                trace: str | Path | None = None, progress: Callable[[str], None] | None = None,
                fps: int = 20, scenario: dict | None = None, injector: Callable | None = None,
                repairer=None) -> EpisodeResult:
    """Run one episode; user mistakes in the task or world raise :class:`BtgenError`.

    ``scenario`` (one of :meth:`Task.scenarios`) gives the initial state, faults, goal and
    limits; by default the task's own (or its first variant's). ``injector``, when given,
    receives the world's :class:`~toolkit.execute.skills.SkillRegistry` and the simulation
    and returns the registry the tree runs with (failure injection wraps skills this way).
    ``repairer`` (a :class:`toolkit.verify.runtime.RuntimeValidator`) is attached to the
    tree and may splice regenerated subtrees in while it runs; its repairs are reported.
    """
    started = time.perf_counter()
    result = EpisodeResult(task=task.id, seed=seed)
    if scenario is None:          # the task's own scenario, or its first variant
        scenario = task.scenarios()[0]
    initial, faults, goal_spec, limits = (scenario["initial"], scenario["faults"], scenario["goal"],
                                          scenario["limits"])
    world = load_world(task.world)
    palette = find_palette(task.palette).bind(world.bindings())
    report = validate_text(tree_text, palette)
    if not report.valid:
        result.outcome = "invalid_tree"
        result.diagnostics = [d.to_dict() for d in report.errors]
        result.wall_seconds = time.perf_counter() - started
        return result
    try:
        sim = world.simulation(initial, faults, seed)
        evaluate_goal(goal_spec, sim)   # a goal with bad arguments fails now, not after the episode
    except SimError as exc:
        raise BtgenError(error("P006", f"task {task.id}: {exc}", file=task.source,
                               hint="see specs/worlds/README.md for initial states, faults and goal predicates")) from None
    try:
        skills = sim.skills()
        if injector is not None:
            skills = injector(skills, sim)
        document = parse_document(tree_text)
        tree = build_tree(document, palette, skills=skills, clock=sim.clock)
    except ExecutionError as exc:
        result.outcome, result.error = "invalid_tree", str(exc)
        result.wall_seconds = time.perf_counter() - started
        return result
    tree.robot_position = sim.robot_position
    if repairer is not None:
        repairer.attach(tree, document, palette, skills)
    tracer = Tracer(tree, jsonl=trace, keep_transitions=False)
    sink = FrameSink(render, fps) if render else None
    frame_every_ms = 1000.0 / fps
    next_frame_ms = 0.0
    limit_ms = limits.sim_seconds * 1000.0
    status = None
    try:
        while True:
            if tree.tick_count >= limits.ticks:
                result.outcome = "tick_limit"
                break
            if sim.clock.now_ms() >= limit_ms:
                result.outcome = "time_limit"
                break
            status = tree.tick_once()
            if status is SUCCESS or status is FAILURE:
                result.outcome = "finished" if status is SUCCESS else "tree_failed"
                break
            sim.step(task.tick_ms)
            if sink is not None and not sink.still and sim.clock.now_ms() >= next_frame_ms:
                sink.add(sim.render(sink.width, sink.height))
                next_frame_ms += frame_every_ms
            if progress is not None and tree.tick_count % 200 == 0:
                progress(f"{task.id}: tick {tree.tick_count}, t={sim.clock.now_s():.1f}s")
    except ExecutionError as exc:
        result.outcome, result.error = "error", str(exc)
    if status is not None and status not in (SUCCESS, FAILURE):
        tree.halt_tree()
    settle_until = sim.clock.now_ms() + SETTLE_MS
    while sim.clock.now_ms() < settle_until:
        sim.step(task.tick_ms)
        if sink is not None and not sink.still and sim.clock.now_ms() >= next_frame_ms:
            sink.add(sim.render(sink.width, sink.height))
            next_frame_ms += frame_every_ms
    if sink is not None:
        if sink.still:
            sink.add(sim.render(sink.width, sink.height))
        sink.close()
    summary = tracer.close()
    goal = evaluate_goal(goal_spec, sim)
    result.root_status = status.value if status is not None else None
    result.goal_satisfied = goal.ok
    result.goal = goal.predicates
    result.success = status is SUCCESS and goal.ok
    result.ticks = tree.tick_count
    result.sim_seconds = round(sim.clock.now_s(), 6)
    result.final_state = sim.state()
    result.failures = [f.to_json() for f in tracer.failures]
    result.node_status = dict(tracer.last_status)
    if repairer is not None:
        repairer.detach()
        result.repairs = [repair.to_json() for repair in repairer.repairs]
        result.stalls = repairer.stalls
    if summary.error and not result.error:
        result.error = summary.error
    result.wall_seconds = time.perf_counter() - started
    return result
