"""Failure injection: fault plans for a (tree, task) pair, how they are applied, and what a tree survives.

A *fault plan* is a short tuple of faults, each of one of two sorts:

* a :class:`SkillFault` acts on one invocation of one primitive: ``(primitive, n, how)``
  means "the n-th time a leaf of type ``primitive`` starts in this episode, it ...":

  ``failure``         returns FAILURE at once (the skill never runs);
  ``hang``            stays RUNNING until a parent halts it (a stateful action only: a
                      condition or a synchronous action cannot be RUNNING in BT.CPP);
  ``stale_output``    runs, but its output port writes are skipped: readers see the
                      previous value (or none, when there was none);
  ``missing_output``  runs, but each output entry it would write is cleared instead.

  An invocation of a stateful action is one ``on_start`` and the ``on_running`` calls
  that follow it; a condition or a synchronous action is invoked on every tick. Faults
  are applied through the episode's ``injector`` hook (:func:`injector_for`), which
  wraps every factory of the world's :class:`~toolkit.execute.skills.SkillRegistry`,
  so a subtree the runtime validator splices in is faulted the same way.
* a :class:`WorldFault` is one of the world's own fault kinds (``specs/worlds/README.md``),
  added to each scenario's ``faults``: ``corridor_blocked`` on a corridor of the world,
  ``door_closed`` / ``door_jammed`` on a door of the world, ``planner_failure``,
  ``sensor_false_negative`` on a sensor the tree reads, ``battery_drain_spike`` when the
  tree manages the battery, ``grasp_slip`` on a cube the tree or the goal names (one
  *more* slip: the first grasp of that cube the scenario does not already make slip).
  Faults that only change what the goal means (a missing object, a low battery at the
  start) are left out: no tree can recover from them.

:func:`build_space` runs the tree once per scenario without faults, counting how often
each primitive is invoked and which output ports it writes; the *single-fault space*
(:meth:`FaultSpace.single_faults`) is every applicable way for each of the first
``invocations`` invocations that really happen, plus each applicable world fault, so
no plan is vacuous. :func:`fault_strategy` and :func:`plan_strategy` are Hypothesis
strategies over the same vocabulary (any invocation up to the observed count, single
and double faults); :meth:`Fuzzer.minimal_failing_plan` searches them with
:func:`hypothesis.find`, whose shrinking returns the smallest plan that breaks the tree.

A plan *survives* when the episode still succeeds (root SUCCESS and goal satisfied) in
every scenario the tree solves without faults. *Robustness* is the fraction of
single-fault plans that survive, enumerated when there are at most ``max_plans`` of
them and sampled with the seed otherwise; with a ``repairer_factory`` (the runtime
validator) the same plans are run again with repairs allowed. ``limit_scale`` multiplies the
time and tick limits of faulted episodes (a variant's limits sit just above what the
reference needs unfaulted, and a recovery takes time).
"""

from __future__ import annotations

import random
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Sequence, Union

from ..execute.skills import FunctionSkill, Skill, SkillRegistry
from ..execute.status import FAILURE, RUNNING
from ..porttypes import blackboard_key

HOWS = ("failure", "hang", "stale_output", "missing_output")
OUTPUT_HOWS = ("stale_output", "missing_output")
#: the navigation sensors a sensor_false_negative fault can target (toolkit/sim/nav/scenario.py)
NAV_SENSORS = ("DetectObject", "IsDoorOpen", "IsObjectAt")
#: manipulation sensor names of sensor_false_negative, by the primitive that reads them
MANIP_SENSORS = {"DetectObject": "detect", "IsObjectVisible": "visible"}
BATTERY_PRIMITIVES = ("IsBatteryLow", "Charge", "GoToDock")
#: where a drawn invocation stops, for conditions that are invoked on every tick
MAX_DRAWN_INVOCATION = 100
DEFAULT_INVOCATIONS = 2
DEFAULT_MAX_PLANS = 60
#: how the failure reason of an injected ``failure`` starts (the tracer and the runtime validator report it)
INJECTED = "injected fault: "


# --------------------------------------------------------------------------- faults and plans
@dataclass(frozen=True, order=True)
class SkillFault:
    """The ``invocation``-th start of a ``primitive`` leaf (1-based, over the episode) goes wrong ``how``."""

    primitive: str
    invocation: int
    how: str

    def __post_init__(self):
        if self.how not in HOWS:
            raise ValueError(f"unknown way for a skill to fail: {self.how!r} (ways: {', '.join(HOWS)})")
        if self.invocation < 1:
            raise ValueError("invocations count from 1")

    @property
    def slot(self) -> tuple:
        return ("skill", self.primitive, self.invocation)

    def describe(self) -> str:
        return f"{self.primitive}#{self.invocation} {self.how}"

    def to_json(self) -> dict:
        return {"type": "skill", "primitive": self.primitive, "invocation": self.invocation, "how": self.how}


@dataclass(frozen=True, order=True)
class WorldFault:
    """One fault of the world's own vocabulary, ``{kind, **args}`` as a task's ``faults:`` list has it."""

    kind: str
    args: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def of(cls, kind: str, **args) -> "WorldFault":
        return cls(kind, tuple(sorted(args.items())))

    @property
    def slot(self) -> tuple:
        return ("world", self.kind, self.args)

    def spec(self) -> dict:
        return {"kind": self.kind, **dict(self.args)}

    def describe(self) -> str:
        inner = ", ".join(f"{k}={v}" for k, v in self.args)
        return f"{self.kind}({inner})" if inner else self.kind

    def to_json(self) -> dict:
        return {"type": "world", **self.spec()}


Fault = Union[SkillFault, WorldFault]
Plan = tuple  # of Fault


def describe_plan(plan: Sequence[Fault]) -> str:
    return "[" + ", ".join(f.describe() for f in plan) + "]"


def canonical(plan: Iterable[Fault]) -> Plan:
    """The plan in a fixed order (order does not change what a plan does), skill faults first."""
    return tuple(sorted(plan, key=lambda f: (isinstance(f, WorldFault), f.describe())))


def fault_from_json(data: dict) -> Fault:
    if data.get("type") == "skill":
        return SkillFault(data["primitive"], int(data["invocation"]), data["how"])
    args = {k: v for k, v in data.items() if k not in ("type", "kind")}
    return WorldFault.of(data["kind"], **args)


# --------------------------------------------------------------------------- applying skill faults
class InjectionLog:
    """Per-episode state of the injector: invocation counts, faults that fired, outputs written."""

    def __init__(self, faults: Iterable[SkillFault] = (), *, record_outputs: bool = False):
        self.faults = {(f.primitive, f.invocation): f for f in faults}
        self.record_outputs = record_outputs
        self.counts: Counter = Counter()
        self.fired: list[dict] = []
        #: primitive -> output ports it wrote (only with record_outputs)
        self.outputs: dict[str, set[str]] = {}
        #: primitive -> "function" (finishes within its tick) or "stateful"
        self.styles: dict[str, str] = {}

    def start(self, primitive: str, node) -> SkillFault | None:
        self.counts[primitive] += 1
        fault = self.faults.get((primitive, self.counts[primitive]))
        if fault is not None:
            tree = getattr(node, "tree", None)
            self.fired.append({"fault": fault.describe(), "node": node.path,
                               "tick": getattr(tree, "tick_count", None)})
        return fault


def _output_key(node, port: str) -> str | None:
    raw = node.raw_port(port)
    if raw is None:
        return None
    if raw in ("{=}", "="):
        return port
    return blackboard_key(raw)


class _Injected:
    """What both wrappers share: route one call of the inner skill, faulted or not."""

    def _setup(self, inner: Skill, primitive: str, log: InjectionLog):
        self.inner, self.primitive, self.log = inner, primitive, log
        self.fault: SkillFault | None = None

    def _call(self, method, node):
        fault = self.fault
        if fault is None or fault.how not in OUTPUT_HOWS:
            if not self.log.record_outputs:
                return method(node)
            return self._patched(method, node, self._recording(node))
        return self._patched(method, node, self._suppressing(node, fault.how))

    def _patched(self, method, node, replacement):
        node.set_output = replacement
        try:
            return method(node)
        finally:
            node.__dict__.pop("set_output", None)

    def _recording(self, node):
        original = type(node).set_output

        def set_output(port, value):
            self.log.outputs.setdefault(self.primitive, set()).add(port)
            return original(node, port, value)

        return set_output

    def _suppressing(self, node, how: str):
        def set_output(port, value):
            if how == "missing_output":
                key = _output_key(node, port)
                entry = node.blackboard.find(key) if key is not None else None
                if entry is not None:
                    entry.value = None
            return True          # the skill believes it wrote

        return set_output

    def _begin(self, node):
        self.fault = self.log.start(self.primitive, node)
        reason = getattr(node, "failure_reason", None)
        if isinstance(reason, str) and reason.startswith(INJECTED):
            node.failure_reason = None          # not a later, real failure's reason
        if self.fault is not None and self.fault.how == "failure":
            self.fault = None
            node.failure_reason = f"{INJECTED}{self.primitive} fails (invocation {self.log.counts[self.primitive]})"
            return FAILURE
        return None

    def _finish(self, status):
        if status is not RUNNING:
            self.fault = None
        return status


class InjectedSkill(_Injected, Skill):
    """A stateful skill under the fault plan."""

    def __init__(self, inner: Skill, primitive: str, log: InjectionLog):
        self._setup(inner, primitive, log)
        log.styles.setdefault(primitive, "stateful")

    def on_start(self, node):
        failed = self._begin(node)
        if failed is not None:
            return failed
        if self.fault is not None and self.fault.how == "hang":
            return RUNNING
        return self._finish(self._call(self.inner.on_start, node))

    def on_running(self, node):
        if self.fault is not None and self.fault.how == "hang":
            return RUNNING
        return self._finish(self._call(self.inner.on_running, node))

    def on_halted(self, node):
        fault, self.fault = self.fault, None
        if fault is not None and fault.how == "hang":
            return              # the inner skill never started
        self.inner.on_halted(node)


class InjectedFunction(_Injected, FunctionSkill):
    """A condition or synchronous action under the fault plan: every tick is one invocation."""

    def __init__(self, inner: FunctionSkill, primitive: str, log: InjectionLog):
        FunctionSkill.__init__(self, inner.function)
        self._setup(inner, primitive, log)
        log.styles.setdefault(primitive, "function")

    def on_start(self, node):
        failed = self._begin(node)
        if failed is not None:
            return failed
        try:
            return self._call(self.inner.on_start, node)
        finally:
            self.fault = None

    on_running = on_start


def injector_for(faults: Iterable[SkillFault], log: InjectionLog | None = None, *,
                 record_outputs: bool = False) -> tuple[Callable, InjectionLog]:
    """An ``injector`` for :func:`toolkit.sim.episode.run_episode` and the log it fills.

    Every factory of the world's registry is wrapped; leaves whose kind is condition are
    asked through ``on_start`` on every tick, which the wrapper counts as an invocation.
    """
    log = log or InjectionLog(faults, record_outputs=record_outputs)

    def inject(skills: SkillRegistry, sim) -> SkillRegistry:
        out = SkillRegistry()
        for name in skills.names():
            out.register(name, _wrapping_factory(skills, name, log))
        return out

    return inject, log


def _wrapping_factory(skills: SkillRegistry, name: str, log: InjectionLog):
    def create():
        inner = skills.create(name)
        if isinstance(inner, FunctionSkill):
            return InjectedFunction(inner, name, log)
        return InjectedSkill(inner, name, log)

    return create


# --------------------------------------------------------------------------- applying world faults
def scaled_limits(scenario: dict, scale: float) -> dict:
    """A copy of ``scenario`` whose simulated-time and tick limits are ``scale`` times its own.

    Variants' limits are set just above what the reference tree needs without faults, and a
    recovery takes time; ``scale > 1`` judges whether a tree recovers at all, not how fast.
    """
    if scale == 1.0:
        return scenario
    from ..sim.task import Limits

    limits = scenario["limits"]
    return {**scenario, "limits": Limits(limits.sim_seconds * scale, max(1, int(round(limits.ticks * scale))))}


def apply_world_faults(scenario: dict, faults: Iterable[WorldFault]) -> dict:
    """A copy of ``scenario`` with the world faults added to its own."""
    out = list(scenario.get("faults") or [])
    for fault in faults:
        spec = fault.spec()
        if fault.kind == "grasp_slip":
            slipping: set[int] = set()
            for other in out:
                if other.get("kind") == "grasp_slip" and other.get("object") == spec["object"]:
                    attempts = other.get("attempt", 1)
                    slipping.update(attempts if isinstance(attempts, list) else [attempts])
            attempt = 1
            while attempt in slipping:
                attempt += 1
            spec = {"kind": "grasp_slip", "object": spec["object"], "attempt": attempt}
        out.append(spec)
    return {**scenario, "faults": out}


# --------------------------------------------------------------------------- the fault space
@dataclass
class PrimitiveUse:
    """A primitive the tree runs: its kind, how often it was invoked, which outputs it wrote."""

    name: str
    kind: str
    style: str
    invocations: int
    outputs: tuple[str, ...] = ()

    def ways(self) -> tuple[str, ...]:
        ways = ["failure"]
        if self.kind == "action" and self.style == "stateful":
            ways.append("hang")
        if self.outputs:
            ways += list(OUTPUT_HOWS)
        return tuple(ways)

    def to_json(self) -> dict:
        return {"kind": self.kind, "style": self.style, "invocations": self.invocations,
                "outputs": list(self.outputs), "ways": list(self.ways())}


@dataclass
class FaultSpace:
    """What can go wrong for one tree on one task (see the module docstring)."""

    task_id: str
    scenarios: list[dict]
    #: scenario name -> the unfaulted episode's summary
    baseline: dict[str, dict]
    primitives: dict[str, PrimitiveUse]
    world: list[WorldFault]
    invocations: int = DEFAULT_INVOCATIONS

    @property
    def passing(self) -> list[dict]:
        """The scenarios the tree solves without faults: the ones plans are judged on."""
        return [s for s in self.scenarios if self.baseline[s["name"]]["success"]]

    def single_faults(self) -> list[Fault]:
        out: list[Fault] = []
        for name in sorted(self.primitives):
            use = self.primitives[name]
            for n in range(1, min(use.invocations, self.invocations) + 1):
                out += [SkillFault(name, n, how) for how in use.ways()]
        return out + list(self.world)

    def to_json(self) -> dict:
        return {"primitives": {n: u.to_json() for n, u in sorted(self.primitives.items())},
                "world_faults": [f.to_json() for f in self.world],
                "invocations": self.invocations, "single_faults": len(self.single_faults())}


def _names_in_tree(tree_text: str) -> set[str]:
    from ..tree.parse import parse_document

    names: set[str] = set()

    def walk(node):
        names.update(str(v) for v in node.attributes.values())
        for child in node.children:
            walk(child)

    for tree in parse_document(tree_text).trees:
        walk(tree)
    return names


def _strings(value: Any) -> set[str]:
    if isinstance(value, str):
        return {value}
    if isinstance(value, dict):
        return set().union(*(_strings(k) | _strings(v) for k, v in value.items())) if value else set()
    if isinstance(value, (list, tuple)):
        return set().union(*(_strings(v) for v in value)) if value else set()
    return set()


def world_faults_for(task, tree_text: str, used: Iterable[str], scenarios: list[dict]) -> list[WorldFault]:
    """The world faults that apply to this tree on this task (policy in the module docstring)."""
    from ..sim.world import load_world

    world = load_world(task.world)
    used = set(used)
    named = _names_in_tree(tree_text) | set().union(*(_strings(s["goal"]) for s in scenarios))

    def in_every(kind: str, key: str, value) -> bool:
        return all(any(f.get("kind") == kind and f.get(key) == value for f in s["faults"] or ())
                   for s in scenarios)

    out: list[WorldFault] = []
    if world.domain == "navigation":
        for corridor in world.corridors:
            if not in_every("corridor_blocked", "corridor", corridor):
                out.append(WorldFault.of("corridor_blocked", corridor=corridor))
        for door in world.doors:
            if not (in_every("door_closed", "door", door) or in_every("door_jammed", "door", door)):
                out.append(WorldFault.of("door_closed", door=door))
            if not in_every("door_jammed", "door", door):
                out.append(WorldFault.of("door_jammed", door=door))
        if used & {"MoveTo", "GoToDock", "ComputePathToPose"}:
            out.append(WorldFault.of("planner_failure", count=1))
        for sensor in NAV_SENSORS:
            if sensor in used:
                out.append(WorldFault.of("sensor_false_negative", count=1, sensor=sensor))
        if used & set(BATTERY_PRIMITIVES):
            out.append(WorldFault.of("battery_drain_spike", factor=3.0, after_m=2.0))
    else:
        if used & {"Pick", "Stack"}:
            for cube in world.objects:
                if cube in named:
                    out.append(WorldFault.of("grasp_slip", object=cube))
        for primitive, sensor in MANIP_SENSORS.items():
            if primitive in used:
                out.append(WorldFault.of("sensor_false_negative", calls=1, sensor=sensor))
    return out


def _episode_summary(result, log: InjectionLog | None = None) -> dict:
    root_failure = next((f for f in result.failures if f.get("reached_root")), None)
    if root_failure is None and result.failures:
        root_failure = result.failures[-1]
    out = {"outcome": result.outcome, "success": result.success, "root_status": result.root_status,
           "goal_satisfied": result.goal_satisfied, "ticks": result.ticks, "sim_seconds": result.sim_seconds,
           "wall_seconds": round(result.wall_seconds, 3)}
    if result.error:
        out["error"] = result.error
    if root_failure is not None and not result.success:
        out["failure"] = {"path": root_failure.get("path"), "reason": root_failure.get("reason")}
    if log is not None:
        out["fired"] = list(log.fired)
    repairs = getattr(result, "repairs", None)
    if repairs:
        out["repairs"] = [{"path": r.get("path"), "accepted": r.get("accepted"), "reason": r.get("reason"),
                           "after": r.get("after"), "error": r.get("error")} for r in repairs]
    return out


def build_space(tree_text: str, task, *, seed: int = 0, invocations: int = DEFAULT_INVOCATIONS,
                scenarios: list[dict] | None = None) -> FaultSpace:
    """Run the tree unfaulted in each scenario, recording invocations and outputs; raise on an invalid tree."""
    from ..errors import BtgenError, error
    from ..palette import find_palette
    from ..sim.episode import run_episode

    scenarios = scenarios if scenarios is not None else task.scenarios()
    palette = find_palette(task.palette)
    baseline: dict[str, dict] = {}
    counts: Counter = Counter()
    outputs: dict[str, set[str]] = {}
    styles: dict[str, str] = {}
    for scenario in scenarios:
        inject, log = injector_for((), record_outputs=True)
        result = run_episode(tree_text, task, seed, scenario=scenario, injector=inject)
        if result.outcome == "invalid_tree":
            detail = result.error or "; ".join(f"{d['code']} {d['message']}" for d in result.diagnostics)
            raise BtgenError(error("F001", f"the tree cannot run on task {task.id}: {detail}"))
        baseline[scenario["name"]] = _episode_summary(result)
        for name, count in log.counts.items():
            counts[name] = max(counts[name], count)
        for name, ports in log.outputs.items():
            outputs.setdefault(name, set()).update(ports)
        styles.update(log.styles)
    primitives = {}
    for name, count in counts.items():
        model = palette.get(name)
        kind = model.kind if model is not None else "action"
        primitives[name] = PrimitiveUse(name, kind, styles.get(name, "stateful"), count,
                                        tuple(sorted(outputs.get(name, ()))))
    world = world_faults_for(task, tree_text, primitives, scenarios)
    return FaultSpace(task.id, scenarios, baseline, primitives, world, invocations)


# --------------------------------------------------------------------------- Hypothesis strategies
def fault_strategy(space: FaultSpace, *, exclude: Iterable[Fault] = ()):
    """One fault over the space's vocabulary: a used primitive, one of its ways, any observed invocation;
    or one of its world faults. Shrinks towards the first primitive, ``failure`` and invocation 1."""
    from hypothesis import strategies as st

    parts = []
    uses = [space.primitives[n] for n in sorted(space.primitives)]
    if uses:
        @st.composite
        def skill_fault(draw):
            use = draw(st.sampled_from(uses))
            how = draw(st.sampled_from(use.ways()))
            top = min(max(use.invocations, space.invocations), MAX_DRAWN_INVOCATION)
            return SkillFault(use.name, draw(st.integers(1, top)), how)

        parts.append(skill_fault())
    if space.world:
        parts.append(st.sampled_from(space.world))
    if not parts:
        return st.nothing()
    strategy = st.one_of(parts)
    excluded = frozenset(exclude)
    if excluded:
        strategy = strategy.filter(lambda fault: fault not in excluded)
    return strategy


def plan_strategy(space: FaultSpace, *, max_faults: int = 2, exclude: Iterable[Fault] = ()):
    """Plans of 1..``max_faults`` faults, at most one per primitive invocation."""
    from hypothesis import strategies as st

    return st.lists(fault_strategy(space, exclude=exclude), min_size=1, max_size=max_faults,
                    unique_by=lambda f: f.slot).map(canonical)


# --------------------------------------------------------------------------- running plans
@dataclass
class PlanOutcome:
    plan: Plan
    survived: bool
    #: one summary per scenario run (stops at the first scenario the plan breaks)
    episodes: list[dict] = field(default_factory=list)
    er: bool = False

    @property
    def broken_in(self) -> str | None:
        return next((e["scenario"] for e in self.episodes if not e["success"]), None)

    def to_json(self) -> dict:
        return {"plan": [f.to_json() for f in self.plan], "describe": describe_plan(self.plan),
                "survived": self.survived, "er": self.er, "episodes": self.episodes}


@dataclass
class Robustness:
    plans: int
    survived: int
    exhaustive: bool
    outcomes: list[PlanOutcome]
    er: bool = False
    wall_seconds: float = 0.0

    @property
    def fraction(self) -> float | None:
        return self.survived / self.plans if self.plans else None

    @property
    def failing(self) -> list[PlanOutcome]:
        return [o for o in self.outcomes if not o.survived]

    @property
    def repairs(self) -> int:
        return sum(len(e.get("repairs", ())) for o in self.outcomes for e in o.episodes)

    def to_json(self) -> dict:
        return {"plans": self.plans, "survived": self.survived, "fraction": self.fraction,
                "exhaustive": self.exhaustive, "er": self.er, "repairs": self.repairs,
                "wall_seconds": round(self.wall_seconds, 3),
                "outcomes": [o.to_json() for o in self.outcomes]}


class Fuzzer:
    """Fault plans for one tree on one task: evaluation (cached), robustness, minimal failing plans.

    ``repairer_factory(task, seed)`` returns a fresh runtime validator for one episode; it is
    used by the ``er=True`` variants.
    """

    def __init__(self, tree_text: str, task, *, seed: int = 0, invocations: int = DEFAULT_INVOCATIONS,
                 scenarios: list[dict] | None = None, repairer_factory: Callable | None = None,
                 progress: Callable[[str], None] | None = None, space: FaultSpace | None = None,
                 limit_scale: float = 1.0):
        if limit_scale <= 0:
            raise ValueError("limit_scale must be positive")
        self.tree_text, self.task, self.seed = tree_text, task, seed
        self.limit_scale = float(limit_scale)
        self.repairer_factory = repairer_factory
        self.progress = progress
        self.space = space or build_space(tree_text, task, seed=seed, invocations=invocations, scenarios=scenarios)
        self._cache: dict[tuple, PlanOutcome] = {}
        self.episodes_run = 0

    def _say(self, line: str) -> None:
        if self.progress is not None:
            self.progress(line)

    def evaluate(self, plan: Iterable[Fault], *, er: bool = False) -> PlanOutcome:
        """Run ``plan`` in every scenario the tree solves unfaulted; stop at the first it breaks."""
        from ..sim.episode import run_episode

        plan = canonical(plan)
        key = (plan, er)
        if key in self._cache:
            return self._cache[key]
        if er and self.repairer_factory is None:
            raise ValueError("er=True needs a repairer_factory")
        skill_faults = [f for f in plan if isinstance(f, SkillFault)]
        world_faults = [f for f in plan if isinstance(f, WorldFault)]
        outcome = PlanOutcome(plan, True, er=er)
        for scenario in self.space.passing:
            inject, log = injector_for(skill_faults)
            repairer = self.repairer_factory(self.task, self.seed) if er else None
            faulted = scaled_limits(apply_world_faults(scenario, world_faults), self.limit_scale)
            result = run_episode(self.tree_text, self.task, self.seed, scenario=faulted, injector=inject,
                                 repairer=repairer)
            self.episodes_run += 1
            outcome.episodes.append({"scenario": scenario["name"], **_episode_summary(result, log)})
            if not result.success:
                outcome.survived = False
                break
        self._cache[key] = outcome
        return outcome

    def single_plans(self, max_plans: int | None = DEFAULT_MAX_PLANS, *, seed: int | None = None) -> tuple[list[Plan], bool]:
        """The single-fault plans to judge robustness on, and whether they are the whole space."""
        faults = self.space.single_faults()
        if max_plans is None or len(faults) <= max_plans:
            return [(f,) for f in faults], True
        rng = random.Random(self.seed if seed is None else seed)
        chosen = sorted(rng.sample(range(len(faults)), max_plans))
        return [(faults[i],) for i in chosen], False

    def robustness(self, max_plans: int | None = DEFAULT_MAX_PLANS, *, er: bool = False,
                   seed: int | None = None) -> Robustness:
        started = time.perf_counter()
        plans, exhaustive = self.single_plans(max_plans, seed=seed)
        outcomes = []
        for index, plan in enumerate(plans, 1):
            outcome = self.evaluate(plan, er=er)
            outcomes.append(outcome)
            verdict = "survived" if outcome.survived else f"broken in {outcome.broken_in}"
            self._say(f"{self.task.id}{' (er)' if er else ''}: plan {index}/{len(plans)} "
                      f"{describe_plan(plan)}: {verdict}")
        survived = sum(o.survived for o in outcomes)
        return Robustness(len(plans), survived, exhaustive, outcomes, er, time.perf_counter() - started)

    def minimal_failing_plan(self, *, max_examples: int = 20, seed: int | None = None, max_faults: int = 2,
                             exclude: Iterable[Fault] = (), er: bool = False) -> PlanOutcome | None:
        """The smallest plan Hypothesis finds that breaks the tree (shrunk), or None within ``max_examples``.

        ``exclude`` leaves faults out of the search (e.g. single faults already known to break it,
        so that what is found is a combination of faults that each survive alone).
        """
        from random import Random

        from hypothesis import HealthCheck, Phase, find, settings
        from hypothesis.errors import NoSuchExample, Unsatisfiable

        if not self.space.primitives and not self.space.world:
            return None
        strategy = plan_strategy(self.space, max_faults=max_faults, exclude=exclude)
        config = settings(max_examples=max_examples, database=None, deadline=None,
                          phases=(Phase.generate, Phase.shrink), suppress_health_check=list(HealthCheck))
        tried = [0]

        def breaks(plan) -> bool:
            tried[0] += 1
            outcome = self.evaluate(plan, er=er)
            self._say(f"{self.task.id}: search {tried[0]}: {describe_plan(outcome.plan)}: "
                      f"{'survived' if outcome.survived else 'broken'}")
            return not outcome.survived

        try:
            plan = find(strategy, breaks, settings=config,
                        random=Random(self.seed if seed is None else seed))
        except (NoSuchExample, Unsatisfiable):   # nothing breaks it, or every fault is excluded
            return None
        return self.evaluate(plan, er=er)


def make_repairer_factory(generator_spec: str, *, max_repairs: int = 2, options: dict | None = None,
                          stall_s: float | None = None) -> Callable:
    """``(task, seed) -> RuntimeValidator`` over the generator ``generator_spec``, imported lazily."""
    from ..errors import BtgenError, error
    from ..generators import get_generator

    try:
        from .runtime import RuntimeValidator
    except ImportError as exc:  # pragma: no cover - only before the runtime validator exists
        raise BtgenError(error("F002", f"the runtime validator is not available: {exc}")) from None
    generator = get_generator(generator_spec, **(options or {}))

    def factory(task, seed):
        return RuntimeValidator(generator, task, max_repairs=max_repairs, seed=seed, stall_s=stall_s)

    return factory
