"""The conformance plugin: ``pytest conformance/ --generator NAME`` certifies a generator.

One test per task and sample. Each attempt's record travels in the test
report's ``user_properties``, so with pytest-xdist (``-n 2``) the controller
still sees every attempt: it writes each one to the SQLite history at once
(a crash loses at most the attempts in flight; ``--resume RUN`` skips what is
recorded), and at the end computes the metrics, writes the reports and applies
the ``--gate``.
"""

from __future__ import annotations

import fnmatch
import json
import os
import time
import uuid
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "osmesa")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

import pytest  # noqa: E402

PROPERTY = "btgen_attempt"


def pytest_addoption(parser):
    group = parser.getgroup("btgen", "btgen conformance")
    group.addoption("--generator", default="reference",
                    help="generator to certify: reference, file:DIR, command:CMD, openai:MODEL, retrieval, "
                         "or an entry point of group btgen.generators (default: reference)")
    group.addoption("--generator-option", action="append", default=[], metavar="KEY=VALUE",
                    help="option passed to the generator (repeatable), e.g. base_url=http://127.0.0.1:8000/v1")
    group.addoption("--k", type=int, default=1, help="samples per task; pass@k is reported (default 1)")
    group.addoption("--shots", type=int, choices=(0, 1), default=0, help="worked examples in the prompt (default 0)")
    group.addoption("--er", dest="error_recovery", action="store_true", default=True,
                    help="error recovery: send validation errors back for repair, at most twice (default)")
    group.addoption("--no-er", dest="error_recovery", action="store_false", help="no error recovery")
    group.addoption("--tasks", default="*", metavar="GLOB", help="task ids to run (default all), e.g. 'nav-*'")
    group.addoption("--seed", type=int, default=0, help="base seed for sampling and faults (default 0)")
    group.addoption("--temperature", type=float, default=0.0, help="sampling temperature (default 0)")
    group.addoption("--time-budget", type=float, default=120.0, help="seconds per generation call (default 120)")
    group.addoption("--report", default="conformance-report", metavar="DIR",
                    help="write results.json, report.md, junit.xml and index.html here")
    group.addoption("--gate", metavar="FILE", help="YAML release gate; the run fails if a threshold is not met")
    group.addoption("--history", metavar="PATH", help="SQLite results history (default ~/.cache/btgen/history.sqlite)")
    group.addoption("--run-id", metavar="ID", help="name of this run in the history (default: a fresh id)")
    group.addoption("--resume", metavar="ID", help="continue run ID: attempts already recorded are not redone")


class RunState:
    def __init__(self, config):
        self.config = config
        option = config.option
        self.generator_spec = option.generator
        self.options = dict(_parse_option(text) for text in option.generator_option)
        worker = getattr(config, "workerinput", None)
        self.is_controller = worker is None
        if worker is not None:
            self.run_id = worker["btgen_run_id"]
        else:
            self.run_id = option.resume or option.run_id or time.strftime("%Y%m%d-%H%M%S-") + uuid.uuid4().hex[:6]
        self.records = []
        self.history = None
        self.started = time.perf_counter()

    def run_options(self) -> dict:
        option = self.config.option
        return {"k": option.k, "shots": option.shots, "error_recovery": option.error_recovery,
                "tasks": option.tasks, "seed": option.seed, "temperature": option.temperature,
                "generator_options": self.options}

    def open_history(self):
        if self.history is None:
            from toolkit.bench.history import History

            self.history = History(self.config.option.history)
        return self.history


def _parse_option(text: str) -> tuple[str, str]:
    if "=" not in text:
        raise pytest.UsageError(f"--generator-option needs KEY=VALUE, got {text!r}")
    key, value = text.split("=", 1)
    return key.strip(), value


def pytest_configure(config):
    if not hasattr(config.option, "generator"):
        return
    config._btgen = RunState(config)
    state = config._btgen
    if state.is_controller:
        state.open_history().start_run(state.run_id, state.generator_spec, state.run_options())


def pytest_configure_node(node):
    """pytest-xdist: every worker records into the controller's run."""
    node.workerinput["btgen_run_id"] = node.config._btgen.run_id


def _tasks(config):
    from toolkit.sim.task import load_task, tasks_dir

    pattern = config.option.tasks
    tasks = [load_task(path) for path in sorted(tasks_dir().glob("*.yaml"))]
    chosen = [t for t in tasks if fnmatch.fnmatch(t.id, pattern)]
    if not chosen:
        raise pytest.UsageError(f"--tasks {pattern!r} matches none of the {len(tasks)} tasks")
    return chosen


def pytest_generate_tests(metafunc):
    if "task_case" in metafunc.fixturenames:
        config = metafunc.config
        cases = [(task, sample) for task in _tasks(config) for sample in range(config.option.k)]
        metafunc.parametrize("task_case", cases, ids=[f"{t.id}-s{s}" for t, s in cases])


@pytest.fixture(scope="session")
def btgen_state(pytestconfig):
    return pytestconfig._btgen


@pytest.fixture(scope="session")
def generator(btgen_state):
    from toolkit.generators.registry import get_generator

    instance = get_generator(btgen_state.generator_spec, **btgen_state.options)
    yield instance
    instance.close()


@pytest.fixture(scope="session")
def recorded(btgen_state):
    """Attempts already in the history for a resumed run: (task, sample) -> record."""
    if not btgen_state.config.option.resume:
        return {}
    history = btgen_state.open_history()
    return {(r.task, r.sample): r for r in history.records(btgen_state.run_id)}


def pytest_runtest_logreport(report):
    if report.when != "call":
        return
    for name, value in report.user_properties:
        if name == PROPERTY:
            _collect(report.config if hasattr(report, "config") else None, value)


_CONTROLLER: list = []


def _collect(_config, value: str) -> None:
    from toolkit.bench.attempt import AttemptRecord

    state = _CONTROLLER[0] if _CONTROLLER else None
    if state is None or not state.is_controller:
        return
    record = AttemptRecord.from_json(json.loads(value))
    state.records.append(record)
    state.open_history().add(state.run_id, record)


@pytest.hookimpl(tryfirst=True)
def pytest_sessionstart(session):
    if hasattr(session.config, "_btgen"):
        _CONTROLLER[:] = [session.config._btgen]


def pytest_sessionfinish(session, exitstatus):
    state = getattr(session.config, "_btgen", None)
    if state is None or not state.is_controller or not state.records:
        return
    from toolkit.bench.gate import evaluate_gate, load_gate
    from toolkit.bench.metrics import aggregate
    from toolkit.bench.report import write_reports

    option = session.config.option
    records = sorted(state.records, key=lambda r: (r.task, r.sample))
    metrics = aggregate(records, option.k)
    run = {"run_id": state.run_id, "generator": state.generator_spec, "options": state.run_options(),
           "wall_seconds": time.perf_counter() - state.started}
    history = state.open_history()
    history.finish_run(state.run_id, metrics)
    state.paths = write_reports(option.report, run, records, metrics)
    state.metrics = metrics
    state.gate_lines = []
    if option.gate:
        passed, lines = evaluate_gate(load_gate(option.gate), metrics, history, state.run_id)
        state.gate_lines = lines
        state.gate_passed = passed
        if not passed:
            session.exitstatus = 1


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    state = getattr(config, "_btgen", None)
    if state is None or not state.is_controller or not getattr(state, "metrics", None):
        return
    from toolkit.bench.report import _rows

    write = terminalreporter.write_line
    terminalreporter.section(f"btgen conformance: {state.generator_spec} (run {state.run_id})")
    write(f"{'metric':<28}{'easy':>10}{'medium':>10}{'hard':>10}{'overall':>10}")
    for label, cells in _rows(state.metrics):
        write(f"{label:<28}" + "".join(f"{c:>10}" for c in cells))
    overall = state.metrics["overall"]
    write(f"tasks {overall.get('tasks', 0)}, attempts {overall.get('attempts', 0)}; "
          f"reports: {', '.join(str(p) for p in state.paths.values())}")
    for line in state.gate_lines:
        write(f"gate: {line}")
    if state.gate_lines:
        write(f"gate: {'PASSED' if state.gate_passed else 'FAILED'}")
