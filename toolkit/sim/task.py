"""Task specs (``specs/tasks/*.yaml``): what to do, in which world, under which faults, checked how.

A task is data: an operator's description, the action list a prompt offers,
the world and palette, initial-state overrides, faults that make the easy
answer wrong, a goal over the final physical state, structural expectations,
limits, and an optional reference tree. The loader checks every key with line
numbers and never simulates anything.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import BtgenError, Diagnostic, error
from ..yamlspec import check_keys, load_yaml_file

TASK_KEYS = ("id", "domain", "level", "world", "palette", "actions", "description", "initial", "faults",
             "variants", "goal", "structure", "limits", "reference", "tick_ms", "tags")
VARIANT_KEYS = ("name", "initial", "faults", "goal", "limits")
REQUIRED = ("id", "domain", "world", "palette", "description", "goal")
LEVELS = ("easy", "medium", "hard")
DOMAINS = ("navigation", "manipulation")
LIMIT_KEYS = ("sim_seconds", "ticks")
GOAL_COMBINATORS = ("all", "any", "not")


@dataclass
class Limits:
    sim_seconds: float = 240.0
    ticks: int = 20000


@dataclass
class Task:
    id: str
    domain: str
    world: str
    palette: str
    description: str
    goal: Any
    level: str = "easy"
    actions: list[str] = field(default_factory=list)
    initial: dict = field(default_factory=dict)
    faults: list[dict] = field(default_factory=list)
    structure: list = field(default_factory=list)
    limits: Limits = field(default_factory=Limits)
    reference: str | None = None
    tick_ms: float = 50.0
    source: str | None = None
    tags: list[str] = field(default_factory=list)
    #: alternative scenarios the same tree must also solve: {name, initial, faults}
    variants: list[dict] = field(default_factory=list)

    def scenarios(self) -> list[dict]:
        """Each scenario to run: the task's own, or one per variant (initial merged, faults replaced)."""
        if not self.variants:
            return [{"name": "main", "initial": self.initial, "faults": self.faults, "goal": self.goal,
                     "limits": self.limits}]
        out = []
        for index, variant in enumerate(self.variants):
            initial = {**self.initial, **variant.get("initial", {})}
            faults = variant.get("faults", self.faults)
            limits = self.limits
            if "limits" in variant:
                limits = Limits(float(variant["limits"].get("sim_seconds", limits.sim_seconds)),
                                int(variant["limits"].get("ticks", limits.ticks)))
            out.append({"name": variant.get("name", f"variant{index + 1}"), "initial": initial, "faults": faults,
                        "goal": variant.get("goal", self.goal), "limits": limits})
        return out

    def reference_path(self) -> Path | None:
        if not self.reference:
            return None
        base = Path(self.source).parent if self.source else Path.cwd()
        return (base / self.reference).resolve()


def tasks_dir() -> Path:
    return Path(__file__).resolve().parents[2] / "specs" / "tasks"


def check_goal(goal: Any, source: str | None, line: int | None, problems: list[Diagnostic]) -> None:
    """A goal is ``{all: [...]}``, ``{any: [...]}``, ``{not: goal}`` or one ``{predicate: args}``."""
    here = getattr(goal, "line", None) or line
    if not isinstance(goal, dict) or len(goal) != 1:
        problems.append(error("P006", "a goal is a mapping with exactly one key: all, any, not or a predicate",
                              file=source, line=here))
        return
    (key, value), = goal.items()
    if key in ("all", "any"):
        if not isinstance(value, list) or not value:
            problems.append(error("P006", f"{key}: needs a non-empty list of goals", file=source, line=here))
            return
        for item in value:
            check_goal(item, source, here, problems)
    elif key == "not":
        check_goal(value, source, here, problems)


def load_task(path: str | Path) -> Task:
    """Load and check one task file; mistakes raise :class:`BtgenError` with every problem."""
    path = Path(path)
    if not path.is_file():
        candidate = tasks_dir() / f"{path}.yaml"
        if not path.suffix and candidate.is_file():
            path = candidate
        else:
            raise BtgenError(error("P009", f"task {str(path)!r} not found", hint="give a task YAML file"))
    source = str(path)
    data = load_yaml_file(path)
    problems = check_keys(data, allowed=TASK_KEYS, required=REQUIRED, what="task", source=source)
    if problems and not isinstance(data, dict):
        raise BtgenError(*problems)

    def line(key: str) -> int | None:
        return data.line_of(key) if hasattr(data, "line_of") else None

    for key in ("id", "world", "palette", "description"):
        if key in data and not isinstance(data[key], str):
            problems.append(error("P006", f"{key} must be text", file=source, line=line(key)))
    if data.get("domain") is not None and data.get("domain") not in DOMAINS:
        problems.append(error("P006", f"domain must be one of {', '.join(DOMAINS)}", file=source, line=line("domain")))
    if data.get("level", "easy") not in LEVELS:
        problems.append(error("P006", f"level must be one of {', '.join(LEVELS)}", file=source, line=line("level")))
    actions = data.get("actions", [])
    if not isinstance(actions, list) or not all(isinstance(a, str) for a in actions):
        problems.append(error("P006", "actions must be a list of node names", file=source, line=line("actions")))
    initial = data.get("initial", {}) or {}
    if not isinstance(initial, dict):
        problems.append(error("P006", "initial must be a mapping", file=source, line=line("initial")))
    faults = data.get("faults", []) or []
    if not isinstance(faults, list) or not all(isinstance(f, dict) and "kind" in f for f in faults):
        problems.append(error("P006", "faults must be a list of mappings, each with a kind", file=source,
                              line=line("faults")))
    variants = data.get("variants", []) or []
    if not isinstance(variants, list):
        problems.append(error("P006", "variants must be a list of {name, initial, faults}", file=source,
                              line=line("variants")))
        variants = []
    for variant in variants:
        problems += check_keys(variant, allowed=VARIANT_KEYS, what="variant", source=source)
        if isinstance(variant, dict) and "goal" in variant:
            check_goal(variant["goal"], source, getattr(variant, "line", None), problems)
        if isinstance(variant, dict) and "limits" in variant:
            problems += check_keys(variant["limits"], allowed=LIMIT_KEYS, what="variant limits", source=source)
        if isinstance(variant, dict) and not isinstance(variant.get("faults", []) or [], list):
            problems.append(error("P006", "a variant's faults must be a list", file=source,
                                  line=getattr(variant, "line", None)))
    structure = data.get("structure", []) or []
    try:
        from ..bench.structure import StructureError, validate_requirements

        validate_requirements(structure)
    except StructureError as exc:
        problems.append(error("P006", f"structure: {exc}", file=source, line=line("structure")))
    limits = Limits()
    raw_limits = data.get("limits", {}) or {}
    problems += check_keys(raw_limits, allowed=LIMIT_KEYS, what="limits", source=source) if raw_limits else []
    if isinstance(raw_limits, dict):
        try:
            limits = Limits(float(raw_limits.get("sim_seconds", limits.sim_seconds)),
                            int(raw_limits.get("ticks", limits.ticks)))
        except (TypeError, ValueError):
            problems.append(error("P006", "limits must be numbers", file=source, line=line("limits")))
    if "goal" in data:
        check_goal(data["goal"], source, line("goal"), problems)
    try:
        tick_ms = float(data.get("tick_ms", 50.0))
        if tick_ms <= 0:
            raise ValueError
    except (TypeError, ValueError):
        problems.append(error("P006", "tick_ms must be a positive number", file=source, line=line("tick_ms")))
        tick_ms = 50.0
    if problems:
        raise BtgenError(*problems)
    return Task(id=data["id"], domain=data["domain"], world=data["world"], palette=data["palette"],
                description=" ".join(str(data["description"]).split()), goal=_plain(data["goal"]),
                level=data.get("level", "easy"), actions=list(actions), initial=_plain(initial),
                faults=[_plain(f) for f in faults], structure=_plain(data.get("structure", []) or []),
                limits=limits, reference=data.get("reference"), tick_ms=tick_ms, source=source,
                tags=list(data.get("tags", []) or []), variants=[_plain(v) for v in variants])


def _plain(value: Any) -> Any:
    """Drop the line-number subclasses so tasks compare and serialize as plain data."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value
