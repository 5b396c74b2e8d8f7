"""``openai:MODEL``: an OpenAI-compatible chat-completions endpoint, over HTTP with the standard library.

Works with any server that implements ``POST {base_url}/chat/completions``
(OpenAI, vLLM, llama.cpp's server, Ollama, LM Studio...). Options (or
environment): ``base_url`` (``OPENAI_BASE_URL``, default
``https://api.openai.com/v1``), ``api_key`` (``OPENAI_API_KEY``; sent as a
Bearer token when set), ``max_tokens``, ``timeout`` (seconds per HTTP call;
the request's ``time_budget_s`` bounds the whole call) and ``system`` (a
system message put before the prompt).

The prompt (the request's ``prompt``, or :func:`render_prompt`) is sent as the
one user message, with ``n``, ``temperature`` and ``seed`` from the request.
A server that returns fewer choices than ``n`` is asked again for the rest
(with ``seed + 1``, ``seed + 2``...). Token counts come from ``usage``:
``prompt_tokens`` per candidate is the call's, ``completion_tokens`` is the
call's total shared evenly among its choices (the remainder to the first), so
sums over candidates are exact.

Failures are recorded, never raised: an HTTP error status (with the start of
the server's body), a refused connection, or a response without choices is
``R002``; running past the timeout or the time budget is ``R003``. Candidates
received before the failure are kept.
"""

from __future__ import annotations

import json
import os
import socket
import time
import urllib.error
import urllib.parse
import urllib.request

from .base import Candidate, GenerationRequest, GenerationResult, Generator, failure

DEFAULT_BASE_URL = "https://api.openai.com/v1"
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")


class _Failed(Exception):
    def __init__(self, code: str, message: str):
        super().__init__(message)
        self.code, self.message = code, message


class OpenAIGenerator(Generator):
    def __init__(self, model: str | None = None, base_url: str | None = None, api_key: str | None = None,
                 max_tokens: int | str | None = None, timeout: float | str | None = None,
                 system: str | None = None, **options):
        model = options.pop("model", None) or model
        if not model:
            raise TypeError("openai: needs a model name, e.g. openai:gpt-4o-mini")
        if options:
            raise TypeError(f"unknown openai options: {', '.join(sorted(options))}")
        self.model = model
        self.base_url = (base_url or os.environ.get("OPENAI_BASE_URL") or DEFAULT_BASE_URL).rstrip("/")
        self.api_key = api_key if api_key is not None else os.environ.get("OPENAI_API_KEY")
        self.max_tokens = int(max_tokens) if max_tokens is not None else None
        self.timeout = float(timeout) if timeout is not None else None
        self.system = system
        self.name = f"openai:{model}"
        host = urllib.parse.urlsplit(self.base_url).hostname or ""
        handlers = [urllib.request.ProxyHandler({})] if host in LOCAL_HOSTS else []
        self._opener = urllib.request.build_opener(*handlers)

    @property
    def url(self) -> str:
        return self.base_url + "/chat/completions"

    def body(self, request: GenerationRequest, n: int, seed: int) -> dict:
        messages = [{"role": "system", "content": self.system}] if self.system else []
        messages.append({"role": "user", "content": request.rendered_prompt()})
        body = {"model": self.model, "messages": messages, "n": n, "temperature": request.temperature,
                "seed": seed}
        if self.max_tokens is not None:
            body["max_tokens"] = self.max_tokens
        return body

    def _post(self, body: dict, timeout: float) -> dict:
        headers = {"Content-Type": "application/json", "Accept": "application/json"}
        if self.api_key:
            headers["Authorization"] = f"Bearer {self.api_key}"
        http_request = urllib.request.Request(self.url, data=json.dumps(body).encode("utf-8"), headers=headers,
                                              method="POST")
        try:
            with self._opener.open(http_request, timeout=timeout) as response:
                raw = response.read()
        except urllib.error.HTTPError as exc:
            try:
                detail = exc.read().decode("utf-8", "replace").strip()[:300]
            except Exception:  # noqa: BLE001 - the status is what matters
                detail = ""
            raise _Failed("R002", f"HTTP {exc.code} from {self.url}" + (f": {detail}" if detail else "")) from None
        except urllib.error.URLError as exc:
            if isinstance(exc.reason, (TimeoutError, socket.timeout)):
                raise _Failed("R003", f"{self.url} did not answer within {timeout:.3g} s") from None
            raise _Failed("R002", f"cannot reach {self.url}: {exc.reason}") from None
        except (TimeoutError, socket.timeout):
            raise _Failed("R003", f"{self.url} did not answer within {timeout:.3g} s") from None
        except OSError as exc:
            raise _Failed("R002", f"cannot reach {self.url}: {exc}") from None
        try:
            data = json.loads(raw)
        except (json.JSONDecodeError, UnicodeDecodeError):
            raise _Failed("R002", f"{self.url} answered with something that is not JSON: {raw[:120]!r}") from None
        if not isinstance(data, dict) or not isinstance(data.get("choices"), list) or not data["choices"]:
            raise _Failed("R002", f"{self.url} answered without choices")
        return data

    def _complete(self, request: GenerationRequest) -> GenerationResult:
        started = time.perf_counter()
        deadline = started + float(request.time_budget_s)
        wanted = max(1, request.n)
        candidates: list[Candidate] = []
        attempt = 0
        while len(candidates) < wanted:
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                return GenerationResult(candidates, time.perf_counter() - started, failure(
                    "R003", f"time budget of {request.time_budget_s:g} s spent with {len(candidates)} of "
                            f"{wanted} candidates"))
            timeout = min(remaining, self.timeout) if self.timeout else remaining
            t0 = time.perf_counter()
            try:
                data = self._post(self.body(request, wanted - len(candidates), request.seed + attempt), timeout)
            except _Failed as exc:
                return GenerationResult(candidates, time.perf_counter() - started, failure(exc.code, exc.message))
            seconds = time.perf_counter() - t0
            choices = data["choices"][: wanted - len(candidates)]
            usage = data.get("usage") if isinstance(data.get("usage"), dict) else {}
            prompt_tokens = usage.get("prompt_tokens") if isinstance(usage.get("prompt_tokens"), int) else None
            total = usage.get("completion_tokens") if isinstance(usage.get("completion_tokens"), int) else None
            for i, choice in enumerate(choices):
                text = ""
                if isinstance(choice, dict):
                    message = choice.get("message")
                    if isinstance(message, dict) and isinstance(message.get("content"), str):
                        text = message["content"]
                    elif isinstance(choice.get("text"), str):
                        text = choice["text"]
                completion = None
                if total is not None:
                    completion = total // len(choices) + (total % len(choices) if i == 0 else 0)
                candidates.append(Candidate.from_text(text, seconds / len(choices), prompt_tokens=prompt_tokens,
                                                      completion_tokens=completion))
            attempt += 1
        return GenerationResult(candidates, time.perf_counter() - started)

    def generate(self, request: GenerationRequest) -> GenerationResult:
        return self._complete(request)

    def repair(self, request: GenerationRequest) -> GenerationResult:
        return self._complete(request)
