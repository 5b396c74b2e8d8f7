"""Generators: requests and their JSON contract, the prompt, the registry and every built-in generator.

The command generator runs small Python scripts written to tmp_path; the
OpenAI-compatible client talks to a real HTTP server on 127.0.0.1 started here.
"""

from __future__ import annotations

import json
import sys
import textwrap
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib.metadata import EntryPoint, EntryPoints

import pytest

from toolkit.cli import main
from toolkit.errors import BtgenError
from toolkit.generators import (ActionSpec, Candidate, GenerationRequest, GenerationResult, Generator, PortSpec,
                                alpaca_input, get_generator, render_prompt, request_for_task)
from toolkit.generators.corpus import load_corpus, rank, tokens
from toolkit.generators.prompt import INSTRUCTION, REPAIR_INSTRUCTION, parse_alpaca_input
from toolkit.generators.retrieval import map_value, rebind_tree
from toolkit.palette import find_palette
from toolkit.sim.task import load_task, tasks_dir
from toolkit.sim.world import load_world
from toolkit.verify.validator import ValidationOptions, validate_text

TASK_FILES = sorted(tasks_dir().glob("*.yaml"))
TASK_IDS = [p.stem for p in TASK_FILES]

TREE = '<root BTCPP_format="4">\n  <BehaviorTree ID="Main">\n    <MoveTo location="packing"/>\n  </BehaviorTree>\n</root>'


def normal(text: str) -> str:
    return " ".join(text.split())


@pytest.fixture(scope="module")
def tasks() -> dict:
    return {p.stem: load_task(p) for p in TASK_FILES}


@pytest.fixture(scope="module")
def requests(tasks) -> dict:
    """Zero-shot and one-shot requests of every shipped task, built once."""
    return {(tid, shots): request_for_task(task, shots=shots) for tid, task in tasks.items() for shots in (0, 1)}


def bound_palette(task):
    return find_palette(task.palette).bind(load_world(task.world).bindings())


def nav_request(**changes) -> GenerationRequest:
    actions = [ActionSpec("MoveTo", "action", [PortSpec("location", "input", "location", True, ["dock", "packing"])]),
               ActionSpec("IsDoorOpen", "condition", [PortSpec("door", "input", "door", True, ["door_a"])])]
    request = GenerationRequest(task_id="t-1", description="Drive to the packing station.", actions=actions,
                                time_budget_s=10.0)
    for key, value in changes.items():
        setattr(request, key, value)
    return request


# --------------------------------------------------------------------------- requests
def test_request_json_has_the_design_contract_fields(requests):
    data = requests[("nav-medium-01", 0)].to_json()
    assert data["kind"] == "generate" and data["task_id"] == "nav-medium-01"
    assert data["description"].startswith("Bring the robot to the packing station.")
    assert [a["name"] for a in data["actions"]] == ["MoveTo", "IsDoorOpen", "OpenDoor"]
    move = data["actions"][0]
    assert move["kind"] == "action"
    port = move["ports"][0]
    assert {k: port[k] for k in ("name", "direction", "type", "required")} == \
        {"name": "location", "direction": "input", "type": "location", "required": True}
    assert port["values"] == load_world("warehouse").bindings()["location"]
    assert data["actions"][1]["kind"] == "condition"
    assert data["actions"][1]["ports"][0]["values"] == ["door_a"]
    assert data["examples"] == [] and (data["n"], data["seed"], data["temperature"]) == (1, 0, 0.0)
    assert data["prompt"] == render_prompt(requests[("nav-medium-01", 0)])
    assert "failure" not in data and "tree" not in data
    assert data["actions_needed"] is True          # a task's actions are what it needs, not a menu
    assert "actions_needed" not in nav_request().to_json()
    json.dumps(data)  # plain JSON all the way down


def test_enum_ports_carry_their_members(requests):
    request = requests[("nav-hard-01", 0)]
    compute = request.action("ComputePathToPose")
    assert compute.port("planner_id").values == ["AStar", "Dijkstra"]
    assert compute.port("planner_id").default == "AStar"
    assert compute.port("path").direction == "output"
    assert request.action("RecoveryNode").kind == "control"


@pytest.mark.parametrize("key", [(t, s) for t in TASK_IDS for s in (0, 1)], ids=lambda k: f"{k[0]}-{k[1]}shot")
def test_request_json_round_trip(requests, key):
    request = requests[key]
    again = GenerationRequest.from_json(json.loads(json.dumps(request.to_json())))
    assert again == request
    assert GenerationRequest.from_json(request.dumps()) == request


def test_repair_request_round_trip_and_prompt():
    failure = {"path": "Main/Sequence/MoveTo", "node": "MoveTo", "ancestors": ["Sequence"], "blackboard": {}}
    request = nav_request(kind="repair", failure=failure, tree=TREE)
    data = request.to_json()
    assert data["kind"] == "repair" and data["failure"] == failure and data["tree"] == TREE
    assert GenerationRequest.from_json(data) == request
    prompt = render_prompt(request)
    assert prompt.startswith("### Instruction:\n" + REPAIR_INSTRUCTION)
    assert "### Current tree:\n" + TREE in prompt and '"path": "Main/Sequence/MoveTo"' in prompt
    with pytest.raises(ValueError):
        GenerationRequest(kind="fix")


def strings(value):
    """Every string inside a JSON value (keys and values)."""
    if isinstance(value, str):
        yield value
    elif isinstance(value, dict):
        for key, item in value.items():
            yield key
            yield from strings(item)
    elif isinstance(value, list):
        for item in value:
            yield from strings(item)


@pytest.mark.parametrize("task_id", TASK_IDS)
def test_request_never_contains_the_reference_tree(requests, tasks, task_id):
    reference = normal(tasks[task_id].reference_path().read_text())
    body = reference[reference.index("<BehaviorTree"):reference.rindex("</root>")].strip()
    assert len(body) > 40
    for shots in (0, 1):
        request = requests[(task_id, shots)]
        assert body not in normal(request.dumps())
        for text in strings(json.loads(request.dumps())):
            assert body not in normal(text)


def test_one_shot_example_comes_from_the_same_robot_and_can_be_given(tasks, requests):
    example = requests[("manip-medium-02", 1)].examples[0]
    assert "Pick" in example["input"] and "<root" in example["output"]
    assert "MoveTo" not in example["input"]
    given = request_for_task(tasks["nav-easy-01"], shots=1, examples=[{"input": "Go.\n\nActions: [MoveTo]",
                                                                       "output": TREE}])
    assert given.examples == [{"input": "Go.\n\nActions: [MoveTo]", "output": TREE}]
    reference = tasks["nav-easy-01"].reference_path().read_text()
    refused = request_for_task(tasks["nav-easy-01"], shots=1, examples=[{"input": "x", "output": reference}])
    assert refused.examples == []


# --------------------------------------------------------------------------- prompt
def test_alpaca_input_format():
    actions = [ActionSpec("MoveTo", ports=[PortSpec("location", type="location", required=True,
                                                    values=["dock", "packing"])]),
               ActionSpec("IsDoorOpen", "condition", [PortSpec("door", type="door", values=["door_a"])]),
               ActionSpec("Spin")]
    assert alpaca_input("Go  to\n the dock.", actions, values=False) == \
        "Go to the dock.\n\nActions: [MoveTo (parameters: location), IsDoorOpen (parameters: door), Spin]"
    assert alpaca_input("Go.", actions) == ("Go.\n\nActions: [MoveTo (parameters: location), IsDoorOpen "
                                            "(parameters: door), Spin]\nValues: location = dock, packing; "
                                            "door = door_a")
    detect = ActionSpec("DetectObject", ports=[PortSpec("color", type="enum", values=["red", "any"]),
                                               PortSpec("object", "output", "object")])
    assert alpaca_input("x", [detect]) == "x\n\nActions: [DetectObject (parameters: color; outputs: object)]"
    only_out = ActionSpec("Where", ports=[PortSpec("pose", "output", "Pose")])
    assert alpaca_input("x", [only_out]).endswith("[Where (outputs: pose)]")


def test_values_line_compresses_supersets(requests):
    text = requests[("manip-medium-02", 0)].prompt
    line = next(l for l in text.splitlines() if l.startswith("Values: "))
    assert line.startswith("Values: object = red_small, ")
    assert "; place = bin_red, bin_blue, " in line and line.endswith("corner or any object")


def test_parse_alpaca_input_inverts_alpaca_input(requests):
    request = requests[("nav-hard-01", 0)]
    description, names = parse_alpaca_input(alpaca_input(request.description, request.actions))
    assert description == request.description and names == request.action_names
    assert parse_alpaca_input("just prose") == ("just prose", [])


def test_render_prompt_layout(requests):
    request = requests[("nav-medium-01", 1)]
    prompt = render_prompt(request)
    assert prompt.startswith("### Instruction:\n" + INSTRUCTION + "\n\n### Example input:\n")
    assert "### Example output:\n<root" in prompt
    assert "### Input:\n" + alpaca_input(request.description, request.actions) in prompt
    assert prompt.endswith("\n\n### Response:\n")
    assert "### Example" not in requests[("nav-medium-01", 0)].prompt


# --------------------------------------------------------------------------- registry
def test_registry_resolves_the_builtin_specs(tmp_path):
    assert get_generator("reference").name == "reference"
    assert get_generator(f"file:{tmp_path}").name == f"file:{tmp_path}"
    assert get_generator("command:python -c pass").argv == ["python", "-c", "pass"]
    openai = get_generator("openai:tiny", base_url="http://127.0.0.1:9/v1", api_key="k")
    assert openai.model == "tiny" and openai.url == "http://127.0.0.1:9/v1/chat/completions"
    assert get_generator("retrieval").name == "retrieval"


@pytest.mark.parametrize("spec, options", [("nope", {}), ("", {}), ("file", {}), ("command:", {}),
                                           ("openai", {}), ("reference", {"bogus": 1})])
def test_registry_refuses_bad_specs_with_R001(spec, options):
    with pytest.raises(BtgenError) as info:
        get_generator(spec, **options)
    assert info.value.diagnostics[0].code == "R001"


PLUGIN = '''
from toolkit.generators import Candidate, GenerationResult, Generator

class EchoGenerator(Generator):
    def __init__(self, arg=None, greeting="hi"):
        self.arg, self.greeting = arg, greeting
        self.name = "echo"

    def generate(self, request):
        text = f'<root BTCPP_format="4"><BehaviorTree ID="{self.greeting}"><AlwaysSuccess/></BehaviorTree></root>'
        return GenerationResult([Candidate.from_text(text, 0.0)], 0.0)

def broken(*args, **kwargs):
    raise RuntimeError("never")
'''


def test_registry_loads_entry_points(tmp_path, monkeypatch):
    (tmp_path / "btgen_fake_plugin.py").write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    group = "btgen.generators"
    points = EntryPoints([EntryPoint("echo", "btgen_fake_plugin:EchoGenerator", group),
                          EntryPoint("missing", "btgen_no_such_module:Thing", group),
                          EntryPoint("reference", "btgen_fake_plugin:EchoGenerator", group)])
    seen = []

    def fake_entry_points(**selection):
        seen.append(selection)
        return points.select(**selection)

    monkeypatch.setattr("importlib.metadata.entry_points", fake_entry_points)
    generator = get_generator("echo:xyz", greeting="Hello")
    assert generator.arg == "xyz" and generator.greeting == "Hello"
    result = generator.generate(nav_request())
    assert result.candidates[0].xml and 'ID="Hello"' in result.candidates[0].xml
    assert get_generator("echo").arg is None
    assert {"group": group} in seen
    with pytest.raises(BtgenError) as info:
        get_generator("missing")
    assert info.value.diagnostics[0].code == "R001" and "cannot be loaded" in info.value.diagnostics[0].message
    assert type(get_generator("reference")).__name__ == "ReferenceGenerator"   # built-ins win
    from toolkit.generators import available_generators

    assert "echo" in available_generators() and "file:DIR" in available_generators()


def test_generator_base_defaults():
    generator = Generator()
    with pytest.raises(NotImplementedError):
        generator.generate(nav_request())
    with pytest.raises(NotImplementedError):
        generator.repair(nav_request(kind="repair"))
    generator.close()


# --------------------------------------------------------------------------- reference and file
@pytest.mark.parametrize("task_id", TASK_IDS)
def test_reference_generator_returns_the_reference(requests, tasks, task_id):
    result = get_generator("reference").generate(requests[(task_id, 0)])
    assert result.error is None and len(result.candidates) == 1
    candidate = result.candidates[0]
    assert candidate.text == tasks[task_id].reference_path().read_text()
    assert candidate.xml is not None and candidate.seconds >= 0


def test_reference_generator_records_unknown_tasks():
    result = get_generator("reference").generate(nav_request(task_id="no-such-task", n=2))
    assert result.candidates == [] and result.error.startswith("R002:")
    with pytest.raises(NotImplementedError):
        get_generator("reference").repair(nav_request(kind="repair"))


def test_file_generator(tmp_path, requests):
    request = requests[("nav-easy-01", 0)]
    (tmp_path / "nav-easy-01.xml").write_text(TREE)
    (tmp_path / "nav-easy-01.1.xml").write_text("Here you go:\n```xml\n" + TREE + "\n```\nDone.")
    generator = get_generator(f"file:{tmp_path}")
    one = generator.generate(request)
    assert one.error is None and one.candidates[0].text == TREE and one.candidates[0].xml == TREE
    three = generator.generate(GenerationRequest.from_json({**request.to_json(), "n": 3}))
    first, second, third = three.candidates
    assert first.xml == TREE and second.xml == TREE and second.text.startswith("Here you go")
    assert third.xml is None and third.error.startswith("R002:") and "nav-easy-01.2.xml" in third.error
    assert three.error is None
    (tmp_path / "nav-easy-01.0.xml").write_text("no tree here")
    numbered = generator.generate(request)
    assert numbered.candidates[0].text == "no tree here" and numbered.candidates[0].xml is None
    missing = generator.generate(requests[("nav-hard-01", 0)])
    assert missing.candidates[0].error.startswith("R002:") and missing.error.startswith("R002:")


def test_file_generator_reads_the_file_of_the_requested_sample(tmp_path, requests):
    """Regression: the suite asks once per sample with n=1, so sample 1 must read T.1.xml, not T.xml."""
    (tmp_path / "nav-easy-01.xml").write_text(TREE)
    (tmp_path / "nav-easy-01.1.xml").write_text("sample one")
    generator = get_generator(f"file:{tmp_path}")
    second = GenerationRequest.from_json({**requests[("nav-easy-01", 0)].to_json(), "sample": 1})
    assert second.sample == 1 and generator.generate(second).candidates[0].text == "sample one"
    third = GenerationRequest.from_json({**second.to_json(), "sample": 2})
    assert "nav-easy-01.2.xml" in generator.generate(third).candidates[0].error


# --------------------------------------------------------------------------- command
ECHO = '''
import json, sys
request = json.load(sys.stdin)
assert request["kind"] in ("generate", "repair"), request
assert "prompt" in request and request["actions"]
name = request["actions"][0]["name"]
values = request["actions"][0]["ports"][0]["values"] if request["actions"][0]["ports"] else []
tree = ('<root BTCPP_format="4"><BehaviorTree ID="%s"><%s location="%s"/></BehaviorTree></root>'
        % (request["kind"], name, values[-1] if values else ""))
print("loading model...")
print(json.dumps({"candidates": [{"text": tree, "completion_tokens": 12}] * request["n"]}))
'''


def script(tmp_path, name: str, body: str) -> str:
    path = tmp_path / name
    path.write_text(textwrap.dedent(body))
    return f"command:{sys.executable} {path}"


def test_command_generator_echoes_a_tree(tmp_path, requests):
    generator = get_generator(script(tmp_path, "echo.py", ECHO))
    request = GenerationRequest.from_json({**requests[("nav-medium-01", 0)].to_json(), "n": 2})
    result = generator.generate(request)
    assert result.error is None and len(result.candidates) == 2
    candidate = result.candidates[0]
    assert candidate.xml == candidate.text and '<MoveTo location="aisle_far_east"/>' in candidate.xml
    assert candidate.completion_tokens == 12 and candidate.seconds > 0
    repair = generator.repair(nav_request(kind="repair", failure={"path": "Main/MoveTo"}, tree=TREE))
    assert repair.error is None and 'ID="repair"' in repair.candidates[0].xml


def test_command_generator_records_a_failing_exit(tmp_path):
    generator = get_generator(script(tmp_path, "fail.py", """
        import sys
        sys.stdin.read()
        print("model file missing", file=sys.stderr)
        sys.exit(1)
    """))
    result = generator.generate(nav_request())
    assert result.candidates == [] and result.error.startswith("R002:")
    assert "status 1" in result.error and "model file missing" in result.error


def test_command_generator_times_out(tmp_path):
    generator = get_generator(script(tmp_path, "hang.py", """
        import time
        time.sleep(30)
    """))
    started = time.perf_counter()
    result = generator.generate(nav_request(time_budget_s=0.5))
    assert time.perf_counter() - started < 5
    assert result.candidates == [] and result.error.startswith("R003:")
    quick = get_generator(script(tmp_path, "hang2.py", "import time\ntime.sleep(30)\n"), timeout="0.3")
    assert quick.generate(nav_request()).error.startswith("R003:")


@pytest.mark.parametrize("output", ["this is not json", '{"answers": []}', '{"candidates": [{"txt": 1}]}',
                                    "[1, 2]", ""])
def test_command_generator_records_garbage(tmp_path, output):
    generator = get_generator(script(tmp_path, "garbage.py", f"import sys\nsys.stdin.read()\nprint({output!r})\n"))
    result = generator.generate(nav_request())
    assert result.candidates == [] and result.error.startswith("R002:")


def test_command_generator_prose_and_missing_program(tmp_path):
    prose = get_generator(script(tmp_path, "prose.py", """
        import json, sys
        sys.stdin.read()
        print(json.dumps({"candidates": [{"text": "Sure! Here is the tree:\\n" + %r}, {"text": "I cannot."}]}))
    """ % TREE))
    result = prose.generate(nav_request())
    assert result.error is None
    assert result.candidates[0].xml == TREE and result.candidates[1].xml is None
    missing = get_generator(f"command:{tmp_path / 'no-such-program'}").generate(nav_request())
    assert missing.error.startswith("R002:") and "cannot start" in missing.error


# --------------------------------------------------------------------------- openai
class FakeOpenAI(BaseHTTPRequestHandler):
    """/v1/chat/completions with canned trees; the behaviour is picked by the model name."""

    bodies: list = []
    headers_seen: list = []

    def log_message(self, *args):  # quiet
        pass

    def reply(self, status: int, payload: bytes, content_type: str = "application/json"):
        try:
            self.send_response(status)
            self.send_header("Content-Type", content_type)
            self.send_header("Content-Length", str(len(payload)))
            self.end_headers()
            self.wfile.write(payload)
        except OSError:  # the client gave up (the timeout tests)
            pass

    def do_POST(self):
        body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
        type(self).bodies.append(body)
        type(self).headers_seen.append(dict(self.headers))
        if self.path != "/v1/chat/completions":
            return self.reply(404, b'{"error": "not found"}')
        model = body["model"]
        if model == "broken":
            return self.reply(500, b'{"error": {"message": "out of memory"}}')
        if model == "slow":
            time.sleep(1.0)
        if model == "garbage":
            return self.reply(200, b"<html>hello</html>", "text/html")
        count = 1 if model == "one-at-a-time" else body.get("n", 1)
        choices = [{"index": i, "finish_reason": "stop",
                    "message": {"role": "assistant",
                                "content": TREE if i % 2 == 0 else "Here it is:\n```xml\n" + TREE + "\n```"}}
                   for i in range(count)]
        usage = {"prompt_tokens": 321, "completion_tokens": 10 * count + 1, "total_tokens": 321 + 10 * count + 1}
        self.reply(200, json.dumps({"id": "x", "object": "chat.completion", "model": model, "choices": choices,
                                    "usage": usage}).encode())


class QuietServer(ThreadingHTTPServer):
    daemon_threads = True
    block_on_close = False

    def handle_error(self, request, client_address):  # a client that hung up is not a test failure
        pass


@pytest.fixture
def server():
    FakeOpenAI.bodies, FakeOpenAI.headers_seen = [], []
    httpd = QuietServer(("127.0.0.1", 0), FakeOpenAI)
    thread = threading.Thread(target=httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}/v1"
    httpd.shutdown()
    httpd.server_close()


def test_openai_generator_against_a_local_server(server, requests):
    request = GenerationRequest.from_json({**requests[("nav-medium-01", 1)].to_json(), "n": 3, "seed": 7,
                                           "temperature": 0.7})
    generator = get_generator("openai:tiny-bt", base_url=server, api_key="sk-test", max_tokens="512")
    result = generator.generate(request)
    assert result.error is None and len(result.candidates) == 3
    assert [c.xml for c in result.candidates] == [TREE, TREE, TREE]
    assert result.candidates[1].text.startswith("Here it is:")
    assert [c.prompt_tokens for c in result.candidates] == [321, 321, 321]
    assert sum(c.completion_tokens for c in result.candidates) == 31
    (body,) = FakeOpenAI.bodies
    assert body["model"] == "tiny-bt" and body["n"] == 3 and body["temperature"] == 0.7 and body["seed"] == 7
    assert body["max_tokens"] == 512
    assert body["messages"] == [{"role": "user", "content": request.prompt}]
    assert "### Example input:" in body["messages"][0]["content"]
    assert FakeOpenAI.headers_seen[0]["Authorization"] == "Bearer sk-test"


def test_openai_generator_env_system_message_and_repair(server, monkeypatch):
    monkeypatch.setenv("OPENAI_BASE_URL", server)
    monkeypatch.setenv("OPENAI_API_KEY", "sk-env")
    generator = get_generator("openai:tiny-bt", system="You write behavior trees.")
    request = nav_request(kind="repair", failure={"path": "Main/MoveTo"}, tree=TREE)
    result = generator.repair(request)
    assert result.error is None and result.candidates[0].xml == TREE
    body = FakeOpenAI.bodies[-1]
    assert body["messages"][0] == {"role": "system", "content": "You write behavior trees."}
    assert body["messages"][1]["content"] == render_prompt(request)
    assert FakeOpenAI.headers_seen[-1]["Authorization"] == "Bearer sk-env"


def test_openai_generator_asks_again_for_missing_choices(server):
    result = get_generator("openai:one-at-a-time", base_url=server, api_key="").generate(nav_request(n=3, seed=5))
    assert result.error is None and len(result.candidates) == 3
    assert [b["n"] for b in FakeOpenAI.bodies] == [3, 2, 1]
    assert [b["seed"] for b in FakeOpenAI.bodies] == [5, 6, 7]
    assert "Authorization" not in FakeOpenAI.headers_seen[0]


@pytest.mark.parametrize("model, code, words", [("broken", "R002", "HTTP 500"), ("garbage", "R002", "not JSON"),
                                                ("slow", "R003", "did not answer")])
def test_openai_generator_records_errors(server, model, code, words):
    generator = get_generator(f"openai:{model}", base_url=server, api_key="", timeout="0.3")
    result = generator.generate(nav_request())
    assert result.candidates == [] and result.error.startswith(code + ":") and words in result.error


def test_openai_generator_records_refused_connections():
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    result = get_generator("openai:x", base_url=f"http://127.0.0.1:{port}/v1", api_key="").generate(nav_request())
    assert result.error.startswith("R002:") and "cannot reach" in result.error


# --------------------------------------------------------------------------- retrieval
@pytest.mark.parametrize("task_id", TASK_IDS)
def test_retrieval_gives_a_valid_tree_over_the_offered_actions(requests, tasks, task_id):
    task = tasks[task_id]
    result = get_generator("retrieval").generate(requests[(task_id, 0)])
    assert result.error is None and result.candidates[0].xml is not None
    report = validate_text(result.candidates[0].xml, bound_palette(task),
                           options=ValidationOptions(actions=frozenset(task.actions)))
    assert report.valid, [d.format() for d in report.errors]


def test_retrieval_rebinds_names_and_values(requests):
    result = get_generator("retrieval").generate(requests[("manip-medium-02", 0)])
    xml = result.candidates[0].xml
    assert 'target="bin_red"' in xml and "red_bin" not in xml     # red_bin -> the world's bin_red
    assert "MoveArmTo" not in xml                                  # not offered: removed
    hard = get_generator("retrieval").generate(requests[("nav-hard-01", 0)]).candidates[0].xml
    assert 'goal="loading"' in hard and "PipelineSequence" not in hard and "RoundRobin" not in hard
    assert map_value("red_bin", ["bin_blue", "bin_red"], "") == "bin_red"


def test_rebind_maps_unknown_nodes_to_similar_actions():
    request = nav_request()
    xml = ('<root BTCPP_format="4"><BehaviorTree ID="M"><Sequence><Action ID="MoveToPose" location="kitchen"/>'
           '<IsTheDoorOpen door="door_1"/><Dance style="fast"/></Sequence></BehaviorTree></root>')
    out = rebind_tree(xml, request)
    assert '<MoveTo location="packing"/>' in out and '<IsDoorOpen door="door_a"/>' in out
    assert "Dance" not in out and "Action" not in out


def test_retrieval_excludes_an_example_with_the_same_description(tmp_path):
    request = nav_request()
    corpus = tmp_path / "corpus.jsonl"
    same = {"instruction": "x", "input": alpaca_input(request.description, request.actions), "output": TREE}
    other = {"instruction": "x", "input": "Go to the dock and wait there.\n\nActions: [MoveTo]",
             "output": TREE.replace("packing", "dock").replace("Main", "Other")}
    corpus.write_text(json.dumps(same) + "\n" + json.dumps(other) + "\n")
    result = get_generator(f"retrieval:{corpus}").generate(request)
    assert 'ID="Other"' in result.candidates[0].xml
    assert [e.description for e in load_corpus(corpus)][0] == request.description
    assert len(rank(request.description, ["MoveTo"], load_corpus(corpus))) == 1


def test_retrieval_samples_distinct_examples_and_reports_bad_corpora(tmp_path, requests):
    result = get_generator("retrieval").generate(GenerationRequest.from_json(
        {**requests[("nav-medium-01", 0)].to_json(), "n": 2}))
    assert len(result.candidates) == 2 and result.candidates[0].xml != result.candidates[1].xml
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    assert get_generator("retrieval", corpus=str(empty)).generate(nav_request()).error.startswith("R002:")
    assert get_generator(f"retrieval:{tmp_path / 'none.jsonl'}").generate(nav_request()).error.startswith("R002:")


def test_tokens_split_identifiers():
    assert tokens("MoveTo the red_bin, IsDoorOpen cubes") == ["move", "red", "bin", "door", "open", "cube"]


def test_candidate_extraction():
    assert Candidate.from_text(TREE, 0.1).xml == TREE
    assert Candidate.from_text("```xml\n" + TREE + "\n```", 0.1).xml == TREE
    assert Candidate.from_text("no tree", 0.1).xml is None
    assert not GenerationResult([Candidate.from_text("no", 0.0)], 0.0).ok


# --------------------------------------------------------------------------- CLI
def test_cli_generate(capsys, tmp_path, tasks):
    out_file = tmp_path / "tree.xml"
    code = main(["generate", "--generator", "reference", "--task", "nav-medium-01", "-o", str(out_file)])
    out, err = capsys.readouterr()
    reference = tasks["nav-medium-01"].reference_path().read_text()
    assert code == 0 and out.strip() == reference.strip() and out_file.read_text().strip() == reference.strip()
    assert "1 candidate(s) for nav-medium-01" in err
    code = main(["generate", "-g", "retrieval", "-t", str(TASK_FILES[0]), "--n", "2", "--format", "json",
                 "-o", str(tmp_path / "r.xml")])
    data = json.loads(capsys.readouterr()[0])
    assert code == 0 and len(data["candidates"]) == 2 and data["error"] is None
    assert (tmp_path / "r.0.xml").exists() and (tmp_path / "r.1.xml").exists()


def test_cli_generate_errors(capsys, tmp_path):
    assert main(["generate", "-g", "nope", "-t", "nav-medium-01"]) == 2
    assert "R001" in capsys.readouterr()[1]
    assert main(["generate", "-g", f"file:{tmp_path}", "-t", "nav-medium-01"]) == 1
    assert "R002" in capsys.readouterr()[1]
    assert main(["generate", "-g", "reference", "-t", "nav-medium-01", "-O", "novalue"]) == 2
    code = main(["generate", "-g", "reference", "-t", "nav-medium-01", "--shots", "1", "--show-prompt"])
    assert code == 0 and "### Example input:" in capsys.readouterr()[1]


def test_rebind_keeps_child_count_rules():
    request = nav_request(actions=nav_request().actions + [ActionSpec("RecoveryNode", "control", [])])
    xml = ('<root BTCPP_format="4"><BehaviorTree ID="M"><RecoveryNode><MoveTo location="dock"/>'
           '<Dance/></RecoveryNode></BehaviorTree></root>')
    out = rebind_tree(xml, request)
    assert "<AlwaysSuccess/>" in out and "Dance" not in out
    palette = find_palette("mobile_base").bind({"location": ["dock", "packing"], "door": ["door_a"]})
    assert validate_text(out, palette).valid


def test_btgen_generate_says_whether_its_actions_are_needed():
    """``--actions`` names what the task needs; without it the whole palette is a menu."""
    import argparse

    from toolkit.cli.generate import description_request, register

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers(dest="command"))
    base = ["generate", "Drive to the packing station", "--palette", "mobile_base", "--world", "warehouse"]
    named, _ = description_request(parser.parse_args(base + ["--actions", "MoveTo"]))
    menu, _ = description_request(parser.parse_args(base))
    assert named.actions_needed and named.action_names == ["MoveTo"]
    assert not menu.actions_needed and len(menu.actions) > 1
