"""An OpenAI-compatible HTTP server over a generator (``btgen serve``), on the standard library.

Endpoints: ``GET /v1/models`` and ``POST /v1/chat/completions`` (``messages``, ``n``,
``temperature``, ``seed``, ``max_tokens`` or ``max_completion_tokens``; no streaming). ``max_tokens``
only shortens the generator's own budget, and not below 32 tokens under a grammar, which needs
that much room to close the document. The last user message is the prompt,
used verbatim. For grammar-constrained decoding the server rebuilds the request the prompt came
from (:func:`request_from_prompt`): the ``### Input:`` block gives the description and the
offered action names; their ports come from ``--palette`` (bound to ``--world``) when the
server has one, otherwise from the prompt's own ``(parameters: ...; outputs: ...)`` entries and
``Values:`` line. A prompt that starts with the repair instruction is answered in the repair
form; a prompt without an action list is decoded without a grammar.

A body may also carry ``"btgen_request"``, the request's JSON (:meth:`GenerationRequest.to_json`),
which is then used as it is. Errors are JSON ``{"error": {"message", "type", "code"}}`` with
status 400 (bad request), 404 (unknown path) or 500 (the generator failed).
"""

from __future__ import annotations

import json
import re
import sys
import threading
import time
import uuid
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from ..generators.base import ActionSpec, GenerationRequest, PortSpec
from ..generators.prompt import REPAIR_INSTRUCTION, parse_alpaca_input

MAX_BODY = 1 << 20
_BLOCK = re.compile(r"^### ([A-Za-z ]+):\n", re.M)
_ENTRY = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\s*(?:\(([^()]*)\))?")


def _blocks(prompt: str) -> dict[str, str]:
    """``### Title:`` blocks of a rendered prompt (the last one of each title wins)."""
    marks = list(_BLOCK.finditer(prompt))
    found = {}
    for i, mark in enumerate(marks):
        end = marks[i + 1].start() if i + 1 < len(marks) else len(prompt)
        found[mark.group(1)] = prompt[mark.end():end].strip()
    return found


def _prompt_ports(entry: str, values: dict[str, list[str]]) -> list[PortSpec]:
    ports = []
    for part in (entry or "").split(";"):
        label, _, names = part.partition(":")
        direction = "output" if label.strip() == "outputs" else "input"
        for name in (n.strip() for n in names.split(",")):
            if name:
                ports.append(PortSpec(name, direction, name if name in values else "string",
                                      required=direction == "input", values=list(values.get(name, []))))
    return ports


def request_from_prompt(prompt: str, palette=None) -> GenerationRequest:
    """The request a rendered prompt stands for (``prompt`` kept verbatim; actions as described above)."""
    blocks = _blocks(prompt)
    repair = prompt.lstrip().startswith("### Instruction:\n" + REPAIR_INSTRUCTION[:40])
    text = blocks.get("Input", "")
    description, names = parse_alpaca_input(text)
    actions: list[ActionSpec] = []
    if names and palette is not None:
        from ..generators.base import action_specs

        actions = action_specs(palette, names)
    elif names:
        values: dict[str, list[str]] = {}
        match = re.search(r"^Values:\s*(.*)$", text, re.M)
        if match:
            for part in match.group(1).split(";"):
                type_name, _, listed = part.partition("=")
                listed = re.sub(r"\bor any \w+|\bany \w+", "", listed)
                values[type_name.strip()] = [v.strip() for v in listed.split(",") if v.strip()]
        listing = re.search(r"Actions:\s*\[(.*)\]", text, re.S)
        for match in _ENTRY.finditer(listing.group(1) if listing else ""):
            if match.group(1) in names:
                actions.append(ActionSpec(match.group(1), "action", _prompt_ports(match.group(2), values)))
    request = GenerationRequest(kind="repair" if repair else "generate", description=description, actions=actions)
    request.prompt = prompt
    return request


class _Handler(BaseHTTPRequestHandler):
    server_version = "btgen-serve"
    protocol_version = "HTTP/1.1"

    def log_message(self, fmt, *args):  # one line per request on stderr, unless quiet
        if not self.server.quiet:
            print(f"btgen serve: {self.address_string()} {fmt % args}", file=sys.stderr)

    def _send(self, status: int, payload: dict) -> None:
        body = json.dumps(payload).encode("utf-8")
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def _error(self, status: int, message: str, kind: str = "invalid_request_error", code: str | None = None):
        self._send(status, {"error": {"message": message, "type": kind, "code": code}})

    def do_GET(self):  # noqa: N802 - http.server's naming
        if self.path.rstrip("/") in ("/v1/models", "/models"):
            self._send(200, {"object": "list", "data": [{"id": self.server.model_id, "object": "model",
                                                         "created": self.server.started, "owned_by": "btgen"}]})
        else:
            self._error(404, f"no such path {self.path}", code="not_found")

    def do_POST(self):  # noqa: N802
        if self.path.rstrip("/") not in ("/v1/chat/completions", "/chat/completions"):
            self._error(404, f"no such path {self.path}", code="not_found")
            return
        length = int(self.headers.get("Content-Length") or 0)
        if length <= 0 or length > MAX_BODY:
            self._error(400, "the body must be a JSON object of at most 1 MiB")
            return
        try:
            body = json.loads(self.rfile.read(length))
            if not isinstance(body, dict):
                raise ValueError("not an object")
            request = self.server.build_request(body)
        except (ValueError, KeyError, TypeError) as exc:
            self._error(400, f"bad request: {exc}")
            return
        result = self.server.answer(request)
        if result.error and not result.candidates:
            self._error(500, result.error, kind="server_error", code=result.error.split(":")[0])
            return
        choices, completion = [], 0
        for i, candidate in enumerate(result.candidates):
            choices.append({"index": i, "message": {"role": "assistant", "content": candidate.text},
                            "finish_reason": "length" if candidate.error else "stop"})
            completion += candidate.completion_tokens or 0
        prompt_tokens = next((c.prompt_tokens for c in result.candidates if c.prompt_tokens is not None), 0)
        info = getattr(self.server.generator, "model_info", None) or {}
        self._send(200, {"id": "chatcmpl-" + uuid.uuid4().hex[:24], "object": "chat.completion",
                         "created": int(time.time()), "model": self.server.model_id, "choices": choices,
                         "usage": {"prompt_tokens": prompt_tokens, "completion_tokens": completion,
                                   "total_tokens": prompt_tokens + completion},
                         "system_fingerprint": info.get("model"), "btgen": {"seconds": result.seconds,
                                                                            "error": result.error,
                                                                            "notes": info.get("notes", [])}})


class ModelServer(ThreadingHTTPServer):
    """The HTTP server; one generation at a time (the model is shared), requests queue."""

    daemon_threads = True

    def __init__(self, generator, host: str = "127.0.0.1", port: int = 8080, palette=None,
                 model_id: str = "btgenbot2", time_budget: float = 120.0, quiet: bool = False):
        super().__init__((host, port), _Handler)
        self.generator = generator
        self.palette = palette
        self.model_id = model_id
        self.time_budget = float(time_budget)
        self.quiet = quiet
        self.started = int(time.time())
        self._lock = threading.Lock()

    def build_request(self, body: dict) -> GenerationRequest:
        if isinstance(body.get("btgen_request"), dict):
            request = GenerationRequest.from_json(body["btgen_request"])
        else:
            messages = body.get("messages")
            if not isinstance(messages, list) or not messages:
                raise ValueError("'messages' must be a non-empty list")
            users = [m for m in messages if isinstance(m, dict) and m.get("role") == "user"]
            if not users or not isinstance(users[-1].get("content"), str):
                raise ValueError("no user message with text content")
            request = request_from_prompt(users[-1]["content"], self.palette)
        request.n = max(1, min(int(body.get("n") or 1), 16))
        request.temperature = float(body.get("temperature") or 0.0)
        request.seed = int(body.get("seed") or 0)
        limit = body.get("max_completion_tokens", body.get("max_tokens"))
        if limit is not None:
            if int(limit) < 1:
                raise ValueError("max_tokens must be at least 1")
            request.max_tokens = int(limit)
        request.time_budget_s = self.time_budget
        return request

    def answer(self, request: GenerationRequest):
        with self._lock:
            return self.generator(request)


def serve(generator, host: str = "127.0.0.1", port: int = 8080, palette=None, model_id: str = "btgenbot2",
          time_budget: float = 120.0, quiet: bool = False) -> ModelServer:
    """A started server (its ``serve_forever`` runs in a daemon thread); call ``shutdown()`` to stop it."""
    server = ModelServer(generator, host, port, palette, model_id, time_budget, quiet)
    threading.Thread(target=server.serve_forever, name="btgen-serve", daemon=True).start()
    return server
