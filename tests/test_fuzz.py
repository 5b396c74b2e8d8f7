"""Failure injection (toolkit/verify/fuzz.py, btgen fuzz): fault application, properties under drawn plans,
recovery paths that survive every single failure, minimal failing plans, and the CLI's reports."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from toolkit.cli import main
from toolkit.execute.build import build_tree_from_text
from toolkit.execute.skills import Skill, SkillRegistry
from toolkit.execute.status import FAILURE, RUNNING, SUCCESS
from toolkit.generators import Candidate, GenerationResult, Generator
from toolkit.palette import palette_from_data
from toolkit.sim.episode import SETTLE_MS
from toolkit.sim.task import Limits, Task, load_task, tasks_dir
from toolkit.verify.fuzz import (OUTPUT_HOWS, Fuzzer, SkillFault, WorldFault, apply_world_faults, canonical,
                                 injector_for, plan_strategy, scaled_limits)

OUTCOMES = {"finished", "tree_failed", "tick_limit", "time_limit"}
PROPERTY_SETTINGS = settings(max_examples=6, deadline=None, database=None, derandomize=True,
                             suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


def shipped(task_id: str) -> Task:
    return load_task(tasks_dir() / f"{task_id}.yaml")


def office_task(goal, seconds: float = 30.0) -> Task:
    return Task(id="fuzz-office", domain="navigation", world="office", palette="mobile_base",
                description="test task", goal=goal, actions=["MoveTo"], limits=Limits(seconds, 800))


def tree(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


# --------------------------------------------------------------------------- applying faults, no physics
PALETTE = palette_from_data({"palette": "fuzz_test", "nodes": {
    "Produce": {"kind": "action", "ports": {"value": {"direction": "output", "type": "int"}}},
    "Consume": {"kind": "action", "ports": {"value": {"type": "int"}}},
    "Busy": {"kind": "action"},
    "Check": {"kind": "condition"},
}})


class Log:
    def __init__(self):
        self.seen, self.halted, self.produced = [], 0, 0


def registry(log: Log) -> SkillRegistry:
    skills = SkillRegistry()

    @skills.function("Produce")
    def produce(node):
        log.produced += 1
        node.set_output("value", log.produced * 10)
        return SUCCESS

    @skills.function("Consume")
    def consume(node):
        log.seen.append(node.get_input("value"))
        return SUCCESS

    @skills.skill("Busy")
    class Busy(Skill):
        def on_start(self, node):
            self.left = 2
            return RUNNING

        def on_running(self, node):
            self.left -= 1
            return SUCCESS if self.left == 0 else RUNNING

        def on_halted(self, node):
            log.halted += 1

    skills.function("Check")(lambda node: SUCCESS)
    return skills


def run_small(xml: str, faults, ticks: int = 20):
    log = Log()
    inject, injection = injector_for(faults)
    exec_tree = build_tree_from_text(tree(xml), PALETTE, skills=inject(registry(log), None))
    statuses = []
    for _ in range(ticks):
        status = exec_tree.tick_once()
        statuses.append(status)
        if status in (SUCCESS, FAILURE):
            break
        exec_tree.advance(100)
    return log, injection, statuses


TWO_ROUNDS = ('<Sequence><Produce value="{v}"/><Consume value="{v}"/>'
              '<Produce value="{v}"/><Consume value="{v}"/></Sequence>')


def test_without_faults_the_wrapped_skills_behave_as_the_world_defines_them():
    log, injection, statuses = run_small(TWO_ROUNDS, [])
    assert statuses[-1] is SUCCESS and log.seen == [10, 20]
    assert injection.counts == {"Produce": 2, "Consume": 2} and injection.fired == []


def test_stale_output_keeps_the_previous_value_and_missing_output_clears_it():
    log, injection, _ = run_small(TWO_ROUNDS, [SkillFault("Produce", 2, "stale_output")])
    assert log.seen == [10, 10] and log.produced == 2          # the skill ran; its write did not land
    assert [f["fault"] for f in injection.fired] == ["Produce#2 stale_output"]
    log, _, _ = run_small(TWO_ROUNDS, [SkillFault("Produce", 2, "missing_output"), SkillFault("Consume", 2, "failure")])
    assert log.seen == [10]                                    # the cleared entry was never read


def test_stale_output_with_no_previous_value_is_a_missing_value():
    from toolkit.execute.errors import TickError

    with pytest.raises(TickError, match="no value"):
        run_small(TWO_ROUNDS, [SkillFault("Produce", 1, "stale_output")])


def test_a_read_after_missing_output_throws_as_bt_cpp_does():
    from toolkit.execute.errors import TickError

    with pytest.raises(TickError, match="no value"):
        run_small(TWO_ROUNDS, [SkillFault("Produce", 2, "missing_output")])


def test_failure_replaces_one_invocation_only_and_hang_runs_until_halted():
    log, injection, statuses = run_small('<Fallback><Check/><Check/></Fallback>', [SkillFault("Check", 1, "failure")])
    assert statuses == [SUCCESS] and injection.counts["Check"] == 2      # the second Check answered
    # a hung Busy never finishes by itself; a Timeout halts it and the inner skill is never started
    log, injection, statuses = run_small('<Timeout msec="500"><Busy/></Timeout>', [SkillFault("Busy", 1, "hang")])
    assert statuses[-1] is FAILURE and len(statuses) >= 5 and log.halted == 0
    log, _, statuses = run_small('<Timeout msec="500"><Busy/></Timeout>', [])
    assert statuses[-1] is SUCCESS


def test_world_faults_join_the_scenario_and_a_slip_is_one_more_slip():
    scenario = {"name": "s", "faults": [{"kind": "grasp_slip", "object": "red_small", "attempt": 1}],
                "initial": {}, "goal": {}, "limits": Limits(10, 100)}
    out = apply_world_faults(scenario, [WorldFault.of("grasp_slip", object="red_small"),
                                        WorldFault.of("planner_failure", count=1)])
    assert out["faults"][1:] == [{"kind": "grasp_slip", "object": "red_small", "attempt": 2},
                                 {"kind": "planner_failure", "count": 1}]
    assert scenario["faults"] == [{"kind": "grasp_slip", "object": "red_small", "attempt": 1}]
    assert scaled_limits(scenario, 2.0)["limits"] == Limits(20, 200)
    assert canonical([WorldFault.of("planner_failure", count=1), SkillFault("MoveTo", 1, "hang")])[0].how == "hang"


# --------------------------------------------------------------------------- (a) properties under drawn plans
@pytest.fixture(scope="module")
def small_fuzzers():
    """Two small tasks, one scenario each: replanning navigation (outputs on the blackboard) and stacking."""
    out = {}
    for task_id in ("nav-hard-03", "manip-hard-03"):
        task = shipped(task_id)
        out[task_id] = Fuzzer(task.reference_path().read_text(), task, scenarios=task.scenarios()[:1])
    return out


@pytest.mark.parametrize("task_id", ["nav-hard-03", "manip-hard-03"])
def test_the_executor_never_crashes_and_always_stops_within_the_limits(small_fuzzers, task_id):
    fuzzer = small_fuzzers[task_id]
    space = fuzzer.space
    assert space.passing, "the reference tree solves the scenario without faults"
    limits = space.passing[0]["limits"]
    tick_s = fuzzer.task.tick_ms / 1000.0

    @PROPERTY_SETTINGS
    @given(st.data())
    def check(data):
        plan = data.draw(plan_strategy(space, max_faults=2))
        outcome = fuzzer.evaluate(plan)
        drawn.append(plan)
        for episode in outcome.episodes:
            if episode["outcome"] == "error":
                # only BT.CPP's own throw: a read of an entry a faulted skill did not write
                assert any(isinstance(f, SkillFault) and f.how in OUTPUT_HOWS for f in plan), episode
                assert "no value" in episode["error"], episode
            else:
                assert episode["outcome"] in OUTCOMES, episode
            assert episode["ticks"] <= limits.ticks
            assert episode["sim_seconds"] <= limits.sim_seconds + (SETTLE_MS / 1000.0) + tick_s + 1e-6

    drawn = []
    check()
    assert len(set(drawn)) >= 3          # the plans drawn really vary


# --------------------------------------------------------------------------- (b) a recovery survives every failure of X
def test_a_fallback_around_moveto_survives_every_single_failure_of_it():
    task = office_task({"any": [{"at": "room_101"}, {"at": "meeting"}]})
    fuzzer = Fuzzer(tree('<Fallback><MoveTo location="room_101"/><MoveTo location="meeting"/></Fallback>'), task)
    failures_of_x = [f for f in fuzzer.space.single_faults()
                     if isinstance(f, SkillFault) and f.primitive == "MoveTo" and f.how == "failure"]
    assert failures_of_x == [SkillFault("MoveTo", 1, "failure")]      # only the first MoveTo runs unfaulted
    for fault in failures_of_x:
        outcome = fuzzer.evaluate((fault,))
        assert outcome.survived, outcome.episodes
        assert outcome.episodes[0]["fired"][0]["node"].endswith("Fallback/MoveTo")
    # a Fallback does not absorb a hang: without a Timeout, RUNNING forever is not a failure
    hang = fuzzer.evaluate((SkillFault("MoveTo", 1, "hang"),))
    assert not hang.survived and hang.episodes[0]["outcome"] == "time_limit"


def test_a_retry_around_pick_survives_every_single_failure_of_pick():
    task = shipped("manip-easy-01")
    fuzzer = Fuzzer(tree('<Sequence><RetryUntilSuccessful num_attempts="3"><Pick object="red_small"/>'
                         '</RetryUntilSuccessful><Place object="red_small" target="bin_red"/></Sequence>'), task)
    singles = [(f,) for f in fuzzer.space.single_faults()
               if f == WorldFault.of("grasp_slip", object="red_small")
               or (isinstance(f, SkillFault) and f.primitive == "Pick" and f.how == "failure")]
    assert singles == [(SkillFault("Pick", 1, "failure"),), (WorldFault.of("grasp_slip", object="red_small"),)]
    # two attempts of three may fail: the retry still gets the cube in
    for plan in singles + [(SkillFault("Pick", 1, "failure"), SkillFault("Pick", 2, "failure"))]:
        outcome = fuzzer.evaluate(plan)
        assert outcome.survived, (plan, outcome.episodes)
        assert len(outcome.episodes[0]["fired"]) == sum(isinstance(f, SkillFault) for f in plan)


# --------------------------------------------------------------------------- (e) with the runtime validator
class RepeatLeaf(Generator):
    """A regenerating generator: answers a repair with the failing leaf again (its literal ports)."""

    name = "repeat-leaf"

    def generate(self, request):
        raise AssertionError("only repairs are asked for")

    def repair(self, request):
        failure = request.failure
        ports = "".join(f' {k}="{v}"' for k, v in failure["ports"].items() if isinstance(v, str))
        xml = f'<root BTCPP_format="4"><BehaviorTree ID="Repair"><{failure["node"]}{ports}/></BehaviorTree></root>'
        return GenerationResult([Candidate.from_text(xml, seconds=0.0)])


def test_every_failure_that_reaches_the_root_gets_a_logged_repair_attempt():
    from toolkit.verify.runtime import RuntimeValidator

    task = office_task({"at": "kitchen"})
    fuzzer = Fuzzer(tree('<Sequence><MoveTo location="room_101"/><MoveTo location="kitchen"/></Sequence>'), task,
                    repairer_factory=lambda t, seed: RuntimeValidator(RepeatLeaf(), t, max_repairs=2, seed=seed))
    seen = []

    @PROPERTY_SETTINGS
    @given(plan_strategy(fuzzer.space, max_faults=2))
    def check(plan):
        plain, repaired = fuzzer.evaluate(plan), fuzzer.evaluate(plan, er=True)
        reached_root = plain.episodes[0]["outcome"] == "tree_failed"
        repairs = repaired.episodes[0].get("repairs", [])
        seen.append((reached_root, bool(repairs)))
        if reached_root:
            assert repairs, (plan, repaired.episodes)
            for repair in repairs:
                assert repair["path"].startswith("Main/Sequence/MoveTo") and repair["reason"]
                assert repair["accepted"] == (repair["after"] is not None and repair["error"] is None)
        if plain.survived:
            assert repaired.survived and not repairs          # nothing to repair, nothing asked

    check()
    assert any(reached for reached, _ in seen)
    # a transient failure of one step is repaired by running it again
    once = fuzzer.evaluate((SkillFault("MoveTo", 1, "failure"),), er=True)
    assert once.survived and [r["accepted"] for r in once.episodes[0]["repairs"]] == [True]


# --------------------------------------------------------------------------- (c) minimal failing plans
def test_the_minimal_failing_plan_of_a_tree_without_recovery_is_one_fault_on_its_one_step():
    fuzzer = Fuzzer(tree('<MoveTo location="kitchen"/>'), office_task({"at": "kitchen"}))
    found = fuzzer.minimal_failing_plan(max_examples=10, seed=0)
    assert found is not None and not found.survived
    assert found.plan == (SkillFault("MoveTo", 1, "failure"),)


def test_the_search_finds_a_double_fault_when_every_single_one_is_survived():
    task = office_task({"any": [{"at": "room_101"}, {"at": "meeting"}]})
    fuzzer = Fuzzer(tree('<Fallback><MoveTo location="room_101"/><MoveTo location="meeting"/></Fallback>'), task)
    report = fuzzer.robustness()
    assert report.exhaustive and 0 < report.survived < report.plans
    found = fuzzer.minimal_failing_plan(max_examples=25, seed=0, exclude=[o.plan[0] for o in report.failing])
    assert found is not None and len(found.plan) == 2 and not found.survived
    for fault in found.plan:
        assert fuzzer.evaluate((fault,)).survived


# --------------------------------------------------------------------------- (d) the CLI
TASK_YAML = """\
id: fuzz-cli
domain: navigation
world: office
palette: mobile_base
actions: [MoveTo]
description: Go to the kitchen.
goal: {at: kitchen}
limits: {sim_seconds: 30, ticks: 800}
"""


@pytest.fixture()
def cli_files(tmp_path):
    (tmp_path / "task.yaml").write_text(TASK_YAML)
    (tmp_path / "tree.xml").write_text(tree('<MoveTo location="kitchen"/>'))
    return tmp_path


def test_cli_text_report(cli_files, capsys):
    code = main(["fuzz", str(cli_files / "tree.xml"), "--task", str(cli_files / "task.yaml"), "--max-examples", "3"])
    out, err = capsys.readouterr()
    assert code == 0
    assert "robustness: " in out and "single-fault plans survived" in out
    assert "[MoveTo#1 failure]" in out and "tree_failed at Main/MoveTo" in out
    assert "Hypothesis search (3 examples" in out
    assert "fuzz-cli: plan 1/" in err                       # progress goes to stderr


def test_cli_json_report(cli_files, capsys):
    code = main(["fuzz", str(cli_files / "tree.xml"), "--task", str(cli_files / "task.yaml"), "--max-examples", "0",
                 "--format", "json", "--quiet"])
    out, err = capsys.readouterr()
    assert code == 0 and err == ""
    report = json.loads(out)
    robustness = report["robustness"]
    assert robustness["plans"] == report["space"]["single_faults"] and robustness["exhaustive"]
    assert 0 <= robustness["survived"] < robustness["plans"]
    assert robustness["fraction"] == pytest.approx(robustness["survived"] / robustness["plans"])
    described = [p["describe"] for p in report["failing_plans"]]
    assert "[MoveTo#1 failure]" in described and "[MoveTo#1 hang]" in described
    assert report["space"]["primitives"]["MoveTo"]["ways"] == ["failure", "hang"]
    assert report["passing_scenarios"] == ["main"] and report["er"] is None


@pytest.mark.parametrize("extra, code_text", [
    (["--er"], "F003"),
    (["--scenario", "nope"], "F003"),
    (["--max-plans", "0"], "F003"),
])
def test_cli_usage_errors_exit_2_without_a_traceback(cli_files, capsys, extra, code_text):
    code = main(["fuzz", str(cli_files / "tree.xml"), "--task", str(cli_files / "task.yaml"), *extra])
    err = capsys.readouterr().err
    assert code == 2 and code_text in err and "Traceback" not in err


def test_cli_refuses_a_tree_that_cannot_run_on_the_task(cli_files, capsys):
    (cli_files / "bad.xml").write_text(tree('<MoveTo location="the_moon"/>'))
    code = main(["fuzz", str(cli_files / "bad.xml"), "--task", str(cli_files / "task.yaml"), "-q"])
    err = capsys.readouterr().err
    assert code == 2 and "F001" in err


def test_cli_reports_a_tree_that_fails_without_faults(cli_files, capsys):
    (cli_files / "wrong.xml").write_text(tree('<MoveTo location="room_101"/>'))
    code = main(["fuzz", str(cli_files / "wrong.xml"), "--task", str(cli_files / "task.yaml"), "-q"])
    out = capsys.readouterr().out
    assert code == 0
    assert "fails without any fault in: main: finished (root SUCCESS, goal not met)" in out
    assert "robustness: n/a" in out


def test_plans_are_deterministic_and_a_large_space_is_sampled_with_the_seed():
    task = office_task({"at": "kitchen"})
    xml = tree('<MoveTo location="kitchen"/>')
    first, second = Fuzzer(xml, task), Fuzzer(xml, task)
    plan = (WorldFault.of("corridor_blocked", corridor="hall_east"),)
    strip = [{k: v for k, v in e.items() if k != "wall_seconds"} for e in first.evaluate(plan).episodes]
    assert strip == [{k: v for k, v in e.items() if k != "wall_seconds"} for e in second.evaluate(plan).episodes]
    everything, exhaustive = first.single_plans(None)
    assert exhaustive and len(everything) == len(first.space.single_faults()) > 3
    sample, exhaustive = first.single_plans(3, seed=7)
    assert not exhaustive and len(sample) == 3 and set(sample) <= set(everything)
    assert sample == second.single_plans(3, seed=7)[0]


def test_cli_er_with_a_generator_that_cannot_repair_logs_refused_attempts(cli_files, capsys):
    code = main(["fuzz", str(cli_files / "tree.xml"), "--task", str(cli_files / "task.yaml"), "--max-examples", "0",
                 "--er", "--generator", "reference", "--format", "json", "-q"])
    report = json.loads(capsys.readouterr().out)
    er = report["er"]
    assert code == 0 and er["er"] and er["plans"] == report["robustness"]["plans"]
    assert er["survived"] == report["robustness"]["survived"] and er["rescued"] == []
    refused = [r for o in er["outcomes"] for e in o["episodes"] for r in e.get("repairs", [])]
    assert refused and all(not r["accepted"] and "cannot repair" in r["error"] for r in refused)
