"""``reference``: answer with the benchmark task's own reference tree.

An upper bound that tests the harness, not a generator to certify. The request
never carries the reference, so the task is looked up by ``task_id`` among the
task files (``specs/tasks/`` by default, or the folder given as
``reference:DIR`` / ``tasks=DIR``). An unknown task, a task without a reference
or an unreadable file is a recorded error (``R002``); ``n`` samples are ``n``
copies. It cannot repair subtrees.
"""

from __future__ import annotations

import time
from pathlib import Path

from ..errors import BtgenError
from .base import Candidate, GenerationRequest, GenerationResult, Generator, failure


class ReferenceGenerator(Generator):
    def __init__(self, tasks: str | None = None, **options):
        from ..sim.task import tasks_dir

        self.tasks = Path(options.pop("tasks", None) or tasks or tasks_dir())
        self.name = "reference"
        if options:
            raise TypeError(f"unknown reference options: {', '.join(sorted(options))}")

    def find_task(self, task_id: str):
        from ..sim.task import load_task

        direct = self.tasks / f"{task_id}.yaml"
        files = ([direct] if direct.is_file() else []) + sorted(self.tasks.glob("*.yaml"))
        for file in files:
            try:
                task = load_task(file)
            except BtgenError:
                continue
            if task.id == task_id:
                return task
        return None

    def generate(self, request: GenerationRequest) -> GenerationResult:
        started = time.perf_counter()
        task = self.find_task(request.task_id)
        if task is None:
            return GenerationResult([], time.perf_counter() - started,
                                    failure("R002", f"no task {request.task_id!r} in {self.tasks}"))
        path = task.reference_path()
        if path is None:
            return GenerationResult([], time.perf_counter() - started,
                                    failure("R002", f"task {task.id} has no reference tree"))
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            return GenerationResult([], time.perf_counter() - started,
                                    failure("R002", f"cannot read {path}: {exc.strerror or exc}"))
        seconds = time.perf_counter() - started
        candidates = [Candidate.from_text(text, seconds / max(1, request.n)) for _ in range(max(1, request.n))]
        return GenerationResult(candidates, time.perf_counter() - started)
