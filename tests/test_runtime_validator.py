"""The runtime validator: which failures it repairs, how it splices, and end-to-end repairs in the simulator."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from toolkit.execute.build import build_tree
from toolkit.execute.errors import ExecutionError
from toolkit.execute.scripted import ScriptBook
from toolkit.execute.status import FAILURE, SUCCESS
from toolkit.execute.trace import Tracer
from toolkit.generators.base import Candidate, GenerationResult, Generator
from toolkit.sim.episode import run_episode
from toolkit.sim.task import load_task, tasks_dir
from toolkit.tree.parse import parse_document
from toolkit.verify.runtime import RuntimeValidator, escapes, replacement_of

from .treegen import scripted_trees

BLOCKED_REPAIR = ('<root BTCPP_format="4"><BehaviorTree ID="Repair"><Sequence><MoveTo location="door_a_west"/>'
                  '<MoveTo location="loading"/></Sequence></BehaviorTree></root>')
SLIP_REPAIR = ('<root BTCPP_format="4"><BehaviorTree ID="Repair"><RetryUntilSuccessful num_attempts="3">'
               '<Pick object="red_small"/></RetryUntilSuccessful></BehaviorTree></root>')
TO_LOADING = '<root BTCPP_format="4"><BehaviorTree ID="Main"><MoveTo location="loading"/></BehaviorTree></root>'
PICK_PLACE = ('<root BTCPP_format="4"><BehaviorTree ID="Main"><Sequence><Pick object="red_small"/>'
              '<Place object="red_small" target="bin_red"/></Sequence></BehaviorTree></root>')


class ScriptedRepairs(Generator):
    """A regenerating generator for tests: answers every repair request with the next scripted XML."""

    name = "scripted-repairs"

    def __init__(self, *answers: str):
        self.answers = list(answers)
        self.requests = []

    def generate(self, request):
        raise AssertionError("the runtime validator only asks for repairs")

    def repair(self, request):
        self.requests.append(request)
        answer = self.answers[min(len(self.requests), len(self.answers)) - 1]
        return GenerationResult([Candidate.from_text(answer, 0.0)])


def task(name):
    return load_task(tasks_dir() / f"{name}.yaml")


def scenario(task_, name):
    return next(s for s in task_.scenarios() if s["name"] == name)


# --------------------------------------------------------------------------- when a failure escapes
class Predictions:
    """An interceptor that repairs nothing and writes down, for each failing leaf, whether it escapes."""

    def __init__(self, tree):
        self.tree = tree
        self.seen: list[tuple[int, int, bool]] = []
        tree.failure_interceptor = self

    def __call__(self, node):
        if not node.children:
            self.seen.append((self.tree.tick_count, node.uid, escapes(node)))
        return None


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scripted_trees(scripts=False))
def test_escapes_predicts_exactly_which_leaf_failures_reach_the_root(case):
    """The prediction made when a leaf fails agrees with what the tracer later sees happen.

    The tracer marks every failure that was followed by the root failing (a
    Fallback's first child as well as its last); the prediction is made at the
    moment of the failure, so it must be True for exactly the last leaf
    failure before the root failed, and never for one a recovery absorbed.
    """
    xml, outcomes = case
    for mode in ("exactly", "once"):
        book = ScriptBook(outcomes)
        try:
            tree = build_tree(parse_document(xml), stubs=book.stubs())
        except ExecutionError:
            return
        tracer = Tracer(tree, keep_transitions=False, snapshot_blackboard=False)
        predictions = Predictions(tree)
        leaves = {node.uid for node in tree.nodes if not node.children}
        for _ in range(12):
            try:
                status = tree.tick(mode)
            except ExecutionError:
                break
            if status in (SUCCESS, FAILURE):
                break
        records = tracer.failures
        assert [(f.tick, f.uid) for f in records if f.uid in leaves] == [(t, u) for t, u, _ in predictions.seen]
        # out of a prediction's sight (see toolkit/verify/runtime.py): alternatives that turn out SKIPPED,
        # a ParallelAll that fails when a later child finishes
        foreseeable = "K" not in "".join(outcomes.values()) and "ParallelAll" not in xml
        predicted = iter(escaped for _, _, escaped in predictions.seen)
        for index, record in enumerate(records):
            if record.uid not in leaves:
                continue
            escaped = next(predicted)
            last_of_tick = index == len(records) - 1 or records[index + 1].tick != record.tick
            if escaped:
                assert record.reached_root, xml
            elif record.reached_root and last_of_tick and foreseeable:
                pytest.fail(f"the root failed after leaf {record.path} but the prediction said absorbed: {xml}")


@pytest.mark.parametrize("xml, expected", [
    ('<Sequence><A name="a"/><A name="b"/></Sequence>', {"a": True}),
    ('<Fallback><A name="a"/><A name="b"/></Fallback>', {"a": False, "b": True}),
    ('<RetryUntilSuccessful num_attempts="2"><A name="a"/></RetryUntilSuccessful>', {"a": [False, True]}),
    ('<Inverter><A name="a"/></Inverter>', {"a": False}),
    ('<ForceFailure><A name="a"/></ForceFailure>', {"a": True}),
])
def test_escapes_on_small_trees(xml, expected):
    outcomes = {name: "F" * (len(v) if isinstance(v, list) else 1) for name, v in expected.items()}
    outcomes.setdefault("b", "F")
    book = ScriptBook(outcomes)
    tree = build_tree(parse_document(f'<root BTCPP_format="4"><BehaviorTree ID="M">{xml}</BehaviorTree></root>'),
                      stubs=book.stubs())
    predictions = Predictions(tree)
    names = {node.uid: node.name for node in tree.nodes}
    for _ in range(4):
        if tree.tick("once") in (SUCCESS, FAILURE):
            break
    got: dict = {}
    for _, uid, escaped in predictions.seen:
        got.setdefault(names[uid], []).append(escaped)
    for name, value in expected.items():
        assert got[name] == (value if isinstance(value, list) else [value])


# --------------------------------------------------------------------------- end to end in the simulator
def test_a_blocked_corridor_is_repaired_in_the_simulator():
    nav = task("nav-hard-10")
    blocked = scenario(nav, "north_passage_blocked")
    assert not run_episode(TO_LOADING, nav, 0, scenario=blocked).success
    generator = ScriptedRepairs(BLOCKED_REPAIR)
    result = run_episode(TO_LOADING, nav, 0, scenario=blocked, repairer=RuntimeValidator(generator, nav))
    assert result.success and result.outcome == "finished"
    [repair] = result.repairs
    assert repair["accepted"] and repair["path"] == "Main/MoveTo" and "north_passage is blocked" in repair["reason"]
    assert repair["before"] == '<MoveTo location="loading"/>' and 'location="door_a_west"' in repair["after"]
    assert '<MoveTo location="door_a_west"/>' in repair["tree"]
    [request] = generator.requests
    assert request.kind == "repair" and request.failure["path"] == "Main/MoveTo"
    assert request.failure["ports"] == {"location": "loading"} and "blocked" in request.failure["reason"]
    assert "### Failure:" in request.prompt and "<MoveTo location=\"loading\"/>" in request.tree
    [failure] = [f for f in result.failures if f["path"] == "Main/MoveTo"]
    assert failure["repaired"] and failure["recovered"] and not failure["reached_root"]


def test_a_grasp_slip_is_repaired_and_the_rest_of_the_tree_carries_on():
    manip = task("manip-hard-01")
    assert not run_episode(PICK_PLACE, manip, 0).success
    result = run_episode(PICK_PLACE, manip, 0, repairer=RuntimeValidator(ScriptedRepairs(SLIP_REPAIR), manip))
    assert result.success
    [repair] = result.repairs
    assert repair["accepted"] and "slipped" in repair["reason"]
    assert "<RetryUntilSuccessful" in repair["tree"] and '<Place object="red_small" target="bin_red"/>' in repair["tree"]
    assert result.node_status["Main/Sequence/Place"] == "SUCCESS"


def test_an_absorbed_failure_asks_for_nothing():
    nav = task("nav-hard-10")
    guarded = ('<root BTCPP_format="4"><BehaviorTree ID="Main"><Fallback><MoveTo location="loading"/>'
               '<Sequence><MoveTo location="door_a_west"/><MoveTo location="loading"/></Sequence>'
               '</Fallback></BehaviorTree></root>')
    generator = ScriptedRepairs(BLOCKED_REPAIR)
    result = run_episode(guarded, nav, 0, scenario=scenario(nav, "north_passage_blocked"),
                         repairer=RuntimeValidator(generator, nav))
    assert result.success and result.repairs == [] and generator.requests == []


def test_repairs_are_bounded_per_episode():
    nav = task("nav-hard-10")
    hopeless = '<root BTCPP_format="4"><BehaviorTree ID="Repair"><AlwaysFailure/></BehaviorTree></root>'
    generator = ScriptedRepairs(hopeless)
    result = run_episode(TO_LOADING, nav, 0, scenario=scenario(nav, "north_passage_blocked"),
                         repairer=RuntimeValidator(generator, nav, max_repairs=2))
    assert not result.success and result.outcome == "tree_failed"
    assert len(result.repairs) == 2 and all(r["accepted"] for r in result.repairs)
    assert len(generator.requests) == 2
    # the second repair saw the first one's tree, and was asked about the spliced-in node
    assert generator.requests[1].failure["path"] == "Main/AlwaysFailure" and "<AlwaysFailure/>" in generator.requests[1].tree


def test_an_invalid_repair_is_refused_and_the_failure_propagates():
    nav = task("nav-hard-10")
    unoffered = ('<root BTCPP_format="4"><BehaviorTree ID="Repair"><Spin spin_dist="1.57"/></BehaviorTree></root>')
    result = run_episode(TO_LOADING, nav, 0, scenario=scenario(nav, "north_passage_blocked"),
                         repairer=RuntimeValidator(ScriptedRepairs(unoffered), nav, max_repairs=1))
    assert not result.success
    [repair] = result.repairs
    assert not repair["accepted"] and repair["diagnostics"] and repair["diagnostics"][0]["code"] == "V116"


def test_a_generator_that_fails_is_a_refused_repair_not_a_crash():
    class Broken(ScriptedRepairs):
        def repair(self, request):
            raise RuntimeError("model server down")

    nav = task("nav-hard-10")
    result = run_episode(TO_LOADING, nav, 0, scenario=scenario(nav, "north_passage_blocked"),
                         repairer=RuntimeValidator(Broken(), nav))
    assert not result.success and result.outcome == "tree_failed"
    assert [r["error"][:4] for r in result.repairs] == ["R002"]


def test_replacement_of_needs_one_subtree():
    _, subtree = replacement_of(SLIP_REPAIR)
    assert subtree.type_id == "RetryUntilSuccessful"
    with pytest.raises(ValueError):
        replacement_of('<root BTCPP_format="4"><BehaviorTree ID="Repair"/></root>')


def test_the_retrieval_baseline_repairs_a_slip_by_retrying():
    from toolkit.generators import get_generator

    manip = task("manip-hard-01")
    result = run_episode(PICK_PLACE, manip, 0, repairer=RuntimeValidator(get_generator("retrieval"), manip))
    assert result.success
    [repair] = result.repairs
    assert repair["after"].startswith('<RetryUntilSuccessful num_attempts="3">') and '<Pick object="red_small"/>' in repair["after"]


def test_the_retrieval_baseline_says_why_it_cannot_repair():
    from toolkit.generators import GenerationRequest, get_generator

    answer = get_generator("retrieval").repair(GenerationRequest(kind="repair", tree=PICK_PLACE,
                                                                 failure={"path": "Main/Sequence/Nowhere"}))
    assert answer.error.startswith("R002") and "Main/Sequence/Nowhere" in answer.error


WAREHOUSE = ["dock", "shelf_a", "shelf_c", "door_a_west", "packing", "loading", "aisle_east"]


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(stops=st.lists(st.sampled_from(WAREHOUSE), min_size=1, max_size=3),
       guard=st.sampled_from(["none", "fallback", "retry"]))
def test_every_failure_that_would_reach_the_root_gets_a_logged_validated_repair(stops, guard):
    """Property: with a regenerating generator, no failure reaches the root while repairs are left."""
    nav = task("nav-hard-10")
    steps = []
    for stop in stops:
        step = f'<MoveTo location="{stop}"/>'
        if guard == "fallback":
            step = f'<Fallback>{step}<Wait wait_duration="0.5"/></Fallback>'
        elif guard == "retry":
            step = f'<RetryUntilSuccessful num_attempts="2">{step}</RetryUntilSuccessful>'
        steps.append(step)
    tree = f'<root BTCPP_format="4"><BehaviorTree ID="Main"><Sequence>{"".join(steps)}</Sequence></BehaviorTree></root>'
    generator = ScriptedRepairs('<root BTCPP_format="4"><BehaviorTree ID="Repair"><Wait wait_duration="0.5"/>'
                                '</BehaviorTree></root>')
    result = run_episode(tree, nav, 0, scenario=scenario(nav, "glitch_and_blocked"),
                         repairer=RuntimeValidator(generator, nav, max_repairs=8))
    assert result.outcome in ("finished", "tree_failed", "time_limit", "tick_limit"), result.error
    assert len(generator.requests) == len(result.repairs)
    assert all(r["accepted"] and not r["diagnostics"] for r in result.repairs)
    repaired = [f["path"] for f in result.failures if f["repaired"]]
    assert repaired == [r["path"] for r in result.repairs]
    if any(f["reached_root"] for f in result.failures):
        assert len(result.repairs) == 8
    if guard == "fallback":
        assert result.repairs == []      # every MoveTo failure is absorbed by its own Fallback


ROUND = ('<MoveTo location="room_101"/><MoveTo location="meeting"/><MoveTo location="kitchen"/>')


def test_the_stall_watchdog_turns_a_hang_into_a_repaired_failure():
    tour = task("nav-easy-01")
    hanging = f'<root BTCPP_format="4"><BehaviorTree ID="Main"><Sequence><Wait wait_duration="1000"/>{ROUND}</Sequence></BehaviorTree></root>'
    skip = '<root BTCPP_format="4"><BehaviorTree ID="Repair"><AlwaysSuccess/></BehaviorTree></root>'
    assert run_episode(hanging, tour, 0).outcome == "time_limit"
    generator = ScriptedRepairs(skip)
    result = run_episode(hanging, tour, 0, repairer=RuntimeValidator(generator, tour, stall_s=40))
    assert result.success and result.stalls == 1
    [repair] = result.repairs
    assert repair["path"] == "Main/Sequence/Wait" and repair["reason"].startswith("stalled: RUNNING for 40.")
    # without stall_s the watchdog is off: the hang stays a hang
    assert run_episode(hanging, tour, 0, repairer=RuntimeValidator(generator, tour)).outcome == "time_limit"


def test_a_stall_that_the_tree_recovers_from_asks_for_no_repair():
    tour = task("nav-easy-01")
    guarded = (f'<root BTCPP_format="4"><BehaviorTree ID="Main"><Sequence><Fallback><Wait wait_duration="1000"/>'
               f'<AlwaysSuccess/></Fallback>{ROUND}</Sequence></BehaviorTree></root>')
    generator = ScriptedRepairs()
    result = run_episode(guarded, tour, 0, repairer=RuntimeValidator(generator, tour, stall_s=40))
    assert result.success and result.stalls == 1 and result.repairs == [] and generator.requests == []
    [stall] = [f for f in result.failures if f["path"] == "Main/Sequence/Fallback/Wait"]
    assert stall["reason"].startswith("stalled") and stall["recovered"]


# --------------------------------------------------------------------------- a control node that fails on its own
TAKING_TURNS = ('<root BTCPP_format="4"><BehaviorTree ID="Main"><RecoveryNode number_of_retries="5">'
                '<MoveTo location="kitchen"/><RoundRobin><Spin/><BackUp backup_dist="0.3"/><ClearEntireCostmap/>'
                '</RoundRobin></RecoveryNode></BehaviorTree></root>')


def test_a_round_robin_that_runs_out_is_repaired_in_its_own_place():
    """Nav2's RoundRobin without wrap_around returns FAILURE after its last child, even a successful one:
    no leaf fails, so before this the root failed with no repair asked (nav-hard-05's one-shot tree)."""
    nav = task("nav-hard-05")
    flaky = scenario(nav, "flaky_planner")
    plain = run_episode(TAKING_TURNS, nav, 0, scenario=flaky)
    assert not plain.success and plain.node_status["Main/RecoveryNode/RoundRobin"] == "FAILURE"
    generator = ScriptedRepairs('<root BTCPP_format="4"><BehaviorTree ID="Repair"><ClearEntireCostmap/>'
                                '</BehaviorTree></root>')
    result = run_episode(TAKING_TURNS, nav, 0, scenario=flaky, repairer=RuntimeValidator(generator, nav))
    assert result.success, result.outcome
    [repair] = result.repairs
    assert repair["accepted"] and repair["path"] == "Main/RecoveryNode/RoundRobin" and repair["node"] == "RoundRobin"
    assert repair["before"].startswith("<RoundRobin>") and repair["after"] == "<ClearEntireCostmap/>"
    assert "on its own" in repair["reason"]
    [request] = generator.requests
    assert request.failure["node"] == "RoundRobin" and "on its own" in request.failure["reason"]
    assert "<RoundRobin>" not in repair["tree"]


def test_a_failure_is_offered_once_where_it_starts():
    """The Sequence above a failing leaf fails in the same tick; it is not asked about again."""
    nav = task("nav-hard-10")
    wrapped = ('<root BTCPP_format="4"><BehaviorTree ID="Main"><Sequence><MoveTo location="loading"/>'
               '</Sequence></BehaviorTree></root>')
    unoffered = '<root BTCPP_format="4"><BehaviorTree ID="Repair"><Spin spin_dist="1.57"/></BehaviorTree></root>'
    generator = ScriptedRepairs(unoffered)
    result = run_episode(wrapped, nav, 0, scenario=scenario(nav, "north_passage_blocked"),
                         repairer=RuntimeValidator(generator, nav, max_repairs=3))
    assert not result.success
    assert [r["path"] for r in result.repairs] == ["Main/Sequence/MoveTo"] and len(generator.requests) == 1
