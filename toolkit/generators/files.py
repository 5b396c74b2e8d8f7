"""``file:DIR``: pre-generated trees, one file per task (and sample).

Candidate *i* of a request for task ``T`` and sample *s* (the request's
``sample``) is read from ``DIR/T.<s+i>.xml``; for sample 0, ``DIR/T.xml`` is
used when ``DIR/T.0.xml`` does not exist (so a folder of one tree per task
works with ``--k 1``). A file may hold a bare
tree or a model's whole answer (prose, Markdown fence): ``xml`` is what the
extractor finds. A missing or unreadable file is a candidate with ``error``
set (``R002``), never an exception; the result's ``error`` is set only when
no candidate could be read.
"""

from __future__ import annotations

import time
from pathlib import Path

from .base import Candidate, GenerationRequest, GenerationResult, Generator, failure


class FileGenerator(Generator):
    def __init__(self, directory: str | None = None, **options):
        directory = options.pop("dir", None) or directory
        if not directory:
            raise TypeError("file: needs a folder, e.g. file:answers/")
        if options:
            raise TypeError(f"unknown file options: {', '.join(sorted(options))}")
        self.directory = Path(directory)
        self.name = f"file:{directory}"

    def paths(self, task_id: str, i: int) -> list[Path]:
        numbered = self.directory / f"{task_id}.{i}.xml"
        return [numbered, self.directory / f"{task_id}.xml"] if i == 0 else [numbered]

    def generate(self, request: GenerationRequest) -> GenerationResult:
        started = time.perf_counter()
        candidates = []
        for i in range(max(1, request.n)):
            t0 = time.perf_counter()
            paths = self.paths(request.task_id, request.sample + i)
            path = next((p for p in paths if p.is_file()), None)
            if path is None:
                names = " or ".join(str(p) for p in paths)
                candidates.append(Candidate.failed(failure("R002", f"no pre-generated tree {names}"),
                                                   time.perf_counter() - t0))
                continue
            try:
                text = path.read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as exc:
                candidates.append(Candidate.failed(failure("R002", f"cannot read {path}: {exc}"),
                                                   time.perf_counter() - t0))
                continue
            candidates.append(Candidate.from_text(text, time.perf_counter() - t0))
        error = None
        if all(c.error for c in candidates):
            error = candidates[0].error
        return GenerationResult(candidates, time.perf_counter() - started, error)
