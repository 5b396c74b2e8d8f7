"""``btgen serve``: the OpenAI-compatible server over the embedded model, asked by the ``openai:`` generator.

A real HTTP server on 127.0.0.1 (a free port), the real model, the real client.
"""

from __future__ import annotations

import json
import urllib.error
import urllib.request

import pytest

from toolkit.generators import get_generator, request_for_task
from toolkit.generators.prompt import render_prompt
from toolkit.model.server import request_from_prompt, serve
from toolkit.palette import find_palette
from toolkit.sim.task import load_task
from toolkit.sim.world import load_world
from toolkit.verify.validator import ValidationOptions, validate_text

TASK = "nav-medium-03"


@pytest.fixture(scope="module")
def palette():
    task = load_task(TASK)
    return find_palette(task.palette).bind(load_world(task.world).bindings())


@pytest.fixture(scope="module")
def server(palette):
    generator = get_generator("btgenbot2", max_new_tokens="56")
    generator.decoder()
    running = serve(generator, "127.0.0.1", 0, palette=palette, quiet=True)
    yield running
    running.shutdown()
    running.server_close()


def url(server, path: str) -> str:
    host, port = server.server_address[:2]
    return f"http://{host}:{port}{path}"


def test_openai_generator_round_trip(server, palette):
    request = request_for_task(load_task(TASK), time_budget_s=600)
    client = get_generator("openai:btgenbot2", base_url=url(server, "/v1"))
    result = client.generate(request)
    assert result.error is None, result.error
    candidate = result.candidates[0]
    report = validate_text(candidate.text, palette, options=ValidationOptions(actions=frozenset(request.action_names)))
    assert report.valid, (candidate.text, [d.format() for d in report.errors])
    assert candidate.prompt_tokens > 100 and 0 < candidate.completion_tokens <= 64


def test_models_endpoint_and_errors(server):
    with urllib.request.urlopen(url(server, "/v1/models"), timeout=10) as response:
        listing = json.loads(response.read())
    assert listing["data"][0]["id"] == "btgenbot2"
    with pytest.raises(urllib.error.HTTPError) as caught:
        urllib.request.urlopen(url(server, "/v1/nothing"), timeout=10)
    assert caught.value.code == 404
    bad = urllib.request.Request(url(server, "/v1/chat/completions"), data=b'{"messages": []}',
                                 headers={"Content-Type": "application/json"}, method="POST")
    with pytest.raises(urllib.error.HTTPError) as caught:
        urllib.request.urlopen(bad, timeout=10)
    assert caught.value.code == 400 and "messages" in json.loads(caught.value.read())["error"]["message"]


def test_request_from_prompt_recovers_the_actions(palette):
    request = request_for_task(load_task(TASK), time_budget_s=600)
    with_palette = request_from_prompt(request.prompt, palette)
    assert with_palette.action_names == request.action_names
    assert [p.to_json() for a in with_palette.actions for p in a.ports] == \
        [p.to_json() for a in request.actions for p in a.ports]
    alone = request_from_prompt(request.prompt)  # ports from the prompt text itself
    assert alone.action_names == request.action_names
    move = alone.action("MoveTo")
    assert move is not None and move.port("location").values == request.action("MoveTo").port("location").values
    assert alone.description == " ".join(request.description.split())
    repair = request_from_prompt(render_prompt(type(request)(kind="repair", description="x", actions=request.actions,
                                                              tree="<root/>", failure={})))
    assert repair.kind == "repair"


def test_max_tokens_shortens_the_answer(server):
    request = request_for_task(load_task(TASK), time_budget_s=600)
    sizes = {}
    for limit in (None, 40):
        body = {"messages": [{"role": "user", "content": request.prompt}]}
        if limit is not None:
            body["max_tokens"] = limit
        post = urllib.request.Request(url(server, "/v1/chat/completions"), data=json.dumps(body).encode(),
                                      headers={"Content-Type": "application/json"}, method="POST")
        with urllib.request.urlopen(post, timeout=120) as response:
            sizes[limit] = json.loads(response.read())["usage"]["completion_tokens"]
    # the server's own budget is 56 (plus the closing overrun); max_tokens=40 must start closing sooner
    assert sizes[40] < sizes[None]
    bad = urllib.request.Request(url(server, "/v1/chat/completions"),
                                 data=json.dumps({"messages": [{"role": "user", "content": "x"}],
                                                  "max_tokens": 0}).encode(),
                                 headers={"Content-Type": "application/json"}, method="POST")
    with pytest.raises(urllib.error.HTTPError) as caught:
        urllib.request.urlopen(bad, timeout=10)
    assert caught.value.code == 400
