"""``command:CMD``: any program that speaks the JSON contract of DESIGN.md.

The command line is split with :func:`shlex.split` and run without a shell,
once per request (``generate`` and ``repair`` alike). The request's JSON
(:meth:`GenerationRequest.to_json`, with ``prompt`` filled in) goes to its
stdin; its stdout must be one JSON object ``{"candidates": [{"text": "..."},
...]}``. A candidate may add ``prompt_tokens``, ``completion_tokens`` and
``error``; the response may add a top-level ``error``. When stdout is not one
JSON document, its last non-empty line is tried (programs that log to stdout
before answering still work).

Failures are recorded in :attr:`GenerationResult.error`, never raised:

* the program cannot be started, exits non-zero (with the tail of its stderr),
  or prints no valid response: ``R002``;
* it runs past the time budget (the request's ``time_budget_s``, or the
  ``timeout=`` option): ``R003``; the program and every process it started
  (its process group) are killed.

Each candidate's ``seconds`` is the run's wall time divided by the number of
candidates.
"""

from __future__ import annotations

import json
import os
import shlex
import signal
import subprocess
import time
from dataclasses import replace

from .base import Candidate, GenerationRequest, GenerationResult, Generator, failure

STDERR_TAIL = 400


def _tail(data: bytes) -> str:
    text = data.decode("utf-8", "replace").strip()
    return text[-STDERR_TAIL:]


def parse_response(stdout: str) -> tuple[list[dict] | None, str | None, str | None]:
    """``(candidates, reported error, why unparsable)`` from a program's stdout."""
    attempts = [stdout]
    lines = [line for line in stdout.splitlines() if line.strip()]
    if len(lines) > 1:
        attempts.append(lines[-1])
    data = None
    for attempt in attempts:
        try:
            data = json.loads(attempt)
            break
        except json.JSONDecodeError:
            continue
    if data is None:
        snippet = stdout.strip()[:120] or "nothing"
        return None, None, f"stdout is not JSON: {snippet!r}"
    if not isinstance(data, dict) or not isinstance(data.get("candidates"), list):
        return None, None, 'the response is not an object with a "candidates" list'
    items = []
    for i, item in enumerate(data["candidates"]):
        if not isinstance(item, dict) or not isinstance(item.get("text"), str):
            return None, None, f'candidate {i} is not an object with a "text" string'
        items.append(item)
    reported = data.get("error")
    return items, (str(reported) if reported else None), None


def _int_or_none(value) -> int | None:
    return value if isinstance(value, int) and not isinstance(value, bool) else None


class CommandGenerator(Generator):
    def __init__(self, command: str | None = None, timeout: float | str | None = None, cwd: str | None = None,
                 **options):
        command = options.pop("cmd", None) or command
        if not command or not shlex.split(command):
            raise TypeError("command: needs a command line, e.g. command:'python my_generator.py'")
        if options:
            raise TypeError(f"unknown command options: {', '.join(sorted(options))}")
        self.argv = shlex.split(command)
        self.timeout = float(timeout) if timeout is not None else None
        self.cwd = cwd
        self.name = f"command:{command}"

    def generate(self, request: GenerationRequest) -> GenerationResult:
        return self._run(request)

    def repair(self, request: GenerationRequest) -> GenerationResult:
        return self._run(request)

    def _run(self, request: GenerationRequest) -> GenerationResult:
        if request.prompt is None:
            request = replace(request, prompt=request.rendered_prompt())
        budget = self.timeout if self.timeout is not None else float(request.time_budget_s)
        payload = request.dumps().encode("utf-8")
        started = time.perf_counter()
        try:
            process = subprocess.Popen(self.argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                       stderr=subprocess.PIPE, cwd=self.cwd, start_new_session=(os.name == "posix"))
        except OSError as exc:
            return GenerationResult([], time.perf_counter() - started,
                                    failure("R002", f"cannot start {self.argv[0]!r}: {exc.strerror or exc}"))
        try:
            stdout, stderr = process.communicate(payload, timeout=budget)
        except subprocess.TimeoutExpired:
            self._kill(process)
            return GenerationResult([], time.perf_counter() - started,
                                    failure("R003", f"{self.argv[0]} ran past the time budget of {budget:g} s"))
        seconds = time.perf_counter() - started
        if process.returncode != 0:
            tail = _tail(stderr)
            return GenerationResult([], seconds, failure(
                "R002", f"{self.argv[0]} exited with status {process.returncode}" + (f": {tail}" if tail else "")))
        items, reported, problem = parse_response(stdout.decode("utf-8", "replace"))
        if items is None:
            return GenerationResult([], seconds, failure("R002", f"{self.argv[0]}: {problem}"))
        share = seconds / max(1, len(items))
        candidates = [Candidate.from_text(item["text"], share, prompt_tokens=_int_or_none(item.get("prompt_tokens")),
                                          completion_tokens=_int_or_none(item.get("completion_tokens")),
                                          error=str(item["error"]) if item.get("error") else None)
                      for item in items]
        error = failure("R002", f"{self.argv[0]} reported: {reported}") if reported else None
        if error is None and not candidates:
            error = failure("R002", f"{self.argv[0]} returned no candidates")
        return GenerationResult(candidates, seconds, error)

    @staticmethod
    def _kill(process: subprocess.Popen) -> None:
        try:
            if os.name == "posix":
                os.killpg(process.pid, signal.SIGKILL)
            else:  # pragma: no cover - not POSIX
                process.kill()
        except (ProcessLookupError, PermissionError):
            pass
        try:
            process.communicate(timeout=5)
        except (subprocess.TimeoutExpired, ValueError):
            pass
