"""One conformance attempt: ask a generator for a tree, check it, run it, record everything.

The steps are the paper's pipeline: generate (within a time budget; a
generator that raises, hangs or returns garbage is a recorded failure, never a
crash), extract and validate against the task's palette bound to its world and
its action list, optionally *error recovery* (send the diagnostics back as a
repair request, or regenerate with another seed when the generator cannot
repair, at most ``max_recovery`` times), check the task's structural
requirements, and run the tree in every scenario of the task.
"""

from __future__ import annotations

import threading
import time
from dataclasses import asdict, dataclass, field

from ..palette import find_palette
from ..sim.task import Task
from ..sim.world import load_world
from ..tree.parse import parse_document
from ..verify.validator import ValidationOptions, validate_text
from .run import run_task
from .structure import check_structure

SYNTAX_CODES = ("X001", "X002", "X003", "X004", "X005", "X007", "X009")
COHERENCE_CODES = ("V101", "V116")


@dataclass
class AttemptRecord:
    task: str
    level: str
    domain: str
    sample: int
    seed: int
    generator: str
    success: bool = False
    #: success | generator_error | no_xml | invalid | failed
    outcome: str = ""
    xml_valid: bool = False
    valid: bool = False
    coherent: bool = False
    structure_ok: bool | None = None
    structure: list[dict] = field(default_factory=list)
    generation_seconds: float = 0.0
    prompt_tokens: int | None = None
    completion_tokens: int | None = None
    recovery_attempts: int = 0
    #: runtime repairs (the runtime validator's subtree regenerations), over all scenarios, and how many held
    runtime_repairs: int = 0
    runtime_repairs_accepted: int = 0
    scenarios: list[dict] = field(default_factory=list)
    failures: list[dict] = field(default_factory=list)
    node_status: dict = field(default_factory=dict)
    tree: str | None = None
    diagnostics: list[dict] = field(default_factory=list)
    #: the validator's warnings for the tree (a number the description does not state, V122; an
    #: unreachable child, G203; ...): they do not make it invalid
    warnings: list[dict] = field(default_factory=list)
    error: str | None = None
    #: what wrote the tree, when the generator says (``btgenbot2``: base model, adapter, dtype)
    model: dict | None = None

    def to_json(self) -> dict:
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict) -> "AttemptRecord":
        return cls(**{k: v for k, v in data.items() if k in cls.__dataclass_fields__})


def call_with_budget(function, budget_s: float):
    """Run ``function()`` in a thread; (result, None) or (None, error text) on exception or timeout."""
    box: dict = {}

    def target():
        try:
            box["result"] = function()
        except BaseException as exc:  # a generator's bug must not crash the suite
            box["error"] = f"{type(exc).__name__}: {exc}"

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(budget_s)
    if thread.is_alive():
        return None, f"R003: the generator did not answer within its {budget_s:g} s budget"
    if "error" in box:
        return None, f"R002: the generator raised {box['error']}"
    return box.get("result"), None


def can_repair(generator) -> bool:
    """Does the generator implement subtree regeneration (``repair``) for the runtime validator?"""
    from ..generators.base import Generator

    method = getattr(type(generator), "repair", None)
    return method is not None and method is not Generator.repair


def run_attempt(generator, task: Task, sample: int = 0, *, seed: int = 0, shots: int = 0, error_recovery: bool = True,
                max_recovery: int = 2, time_budget_s: float = 120.0, temperature: float = 0.0,
                examples=(), max_runtime_repairs: int = 2) -> AttemptRecord:
    from dataclasses import replace

    from ..generators.base import request_for_task

    sample_seed = seed + sample
    record = AttemptRecord(task.id, task.level, task.domain, sample, sample_seed, getattr(generator, "name", "?"))
    palette = find_palette(task.palette).bind(load_world(task.world).bindings())
    request = request_for_task(task, shots=shots, examples=examples, n=1, seed=sample_seed,
                               temperature=temperature, time_budget_s=time_budget_s, sample=sample)
    xml, report = _generate(generator, request, record, time_budget_s)
    if xml is not None:
        report = _check(xml, palette, task, record)
    attempts = 0
    while error_recovery and attempts < max_recovery and (xml is None or not record.valid) and \
            record.outcome != "generator_error":
        attempts += 1
        # the inference-time loop: a fresh generation with the rejected answer and the validator's messages
        feedback = {"tree": xml if xml is not None else record.tree, "error": record.error,
                    "errors": [f"{d.get('code')}: {d.get('message')}" for d in record.diagnostics[:8]]}
        retry = replace(request, seed=sample_seed + 1000 * attempts, feedback=feedback, prompt=None)
        retry.prompt = retry.rendered_prompt()
        xml, report = _generate(generator, retry, record, time_budget_s)
        if xml is not None:
            report = _check(xml, palette, task, record)
    record.recovery_attempts = attempts
    if xml is None or not record.valid:
        record.outcome = record.outcome or ("no_xml" if xml is None else "invalid")
        return record
    try:
        record.structure = [c.to_json() for c in check_structure(parse_document(xml), task.structure)]
        record.structure_ok = all(c["ok"] for c in record.structure) if record.structure else None
    except Exception as exc:  # a tree the structure checker cannot read is simply not structural
        record.structure_ok = False
        record.error = f"structure check: {exc}"
    factory = None
    if error_recovery and can_repair(generator):
        from ..verify.runtime import RuntimeValidator

        def factory():
            return RuntimeValidator(generator, task, max_repairs=max_runtime_repairs, time_budget_s=time_budget_s,
                                    seed=sample_seed, temperature=temperature)
    outcome = run_task(xml, task, sample_seed, repairer_factory=factory)
    record.success = outcome.success
    record.outcome = "success" if outcome.success else "failed"
    for name, episode in zip(outcome.scenarios, outcome.episodes):
        record.scenarios.append({"name": name, "success": episode.success, "outcome": episode.outcome,
                                 "goal": episode.goal, "ticks": episode.ticks, "sim_seconds": episode.sim_seconds,
                                 "error": episode.error, "repairs": episode.repairs})
        record.runtime_repairs += len(episode.repairs)
        record.runtime_repairs_accepted += sum(1 for r in episode.repairs if r["accepted"])
    shown = next((e for e in outcome.episodes if not e.success), outcome.episodes[-1] if outcome.episodes else None)
    if shown is not None:
        record.failures = shown.failures[-10:]
        record.node_status = shown.node_status
    return record


def _generate(generator, request, record: AttemptRecord, budget_s: float, fallback=None):
    """Ask once (or fall back to a fresh generation when repair is not supported); the first XML or None."""
    def ask():
        try:
            return generator(request)
        except NotImplementedError:
            if fallback is None:
                raise
            return generator(fallback)

    started = time.perf_counter()
    result, error = call_with_budget(ask, budget_s)
    record.generation_seconds += time.perf_counter() - started
    if error is not None or result is None:
        record.outcome, record.error = "generator_error", error or "R002: the generator returned nothing"
        return None, None
    if result.error and not result.candidates:
        record.outcome, record.error = "generator_error", result.error
        return None, None
    candidate = next((c for c in result.candidates if c.xml), result.candidates[0] if result.candidates else None)
    if candidate is None:
        record.outcome, record.error = "no_xml", result.error or "no candidate"
        return None, None
    for attribute in ("prompt_tokens", "completion_tokens"):
        value = getattr(candidate, attribute, None)
        if value is not None:
            setattr(record, attribute, (getattr(record, attribute) or 0) + value)
    record.tree = candidate.xml or candidate.text
    if getattr(result, "model", None) and record.model is None:
        record.model = dict(result.model)
    if not candidate.xml:
        record.outcome, record.error = "no_xml", candidate.error or "no XML in the answer"
        record.xml_valid = False
        return None, None
    record.outcome = ""
    return candidate.xml, None


def _check(xml: str, palette, task: Task, record: AttemptRecord):
    # a scenario's blackboard starts empty, so a key read before it is written can only fail (G207)
    report = validate_text(xml, palette, options=ValidationOptions(actions=set(task.actions),
                                                                   blackboard_keys=frozenset(),
                                                                   description=task.description))
    codes = {d.code for d in report.errors}
    record.xml_valid = not (codes & set(SYNTAX_CODES))
    record.coherent = record.xml_valid and not (codes & set(COHERENCE_CODES))
    record.valid = report.valid
    record.diagnostics = [d.to_dict() for d in report.errors]
    record.warnings = [d.to_dict() for d in report.warnings]
    record.outcome = "" if report.valid else "invalid"
    return report
