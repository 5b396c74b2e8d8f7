"""The conformance suite itself, run as a user runs it: pytest on conformance/ in a subprocess."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

from .conftest import REPO


def suite(tmp_path, *args, timeout=600) -> subprocess.CompletedProcess:
    env = {**os.environ, "MUJOCO_GL": "osmesa", "PYOPENGL_PLATFORM": "osmesa"}
    command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(REPO / "conformance"),
               "--history", str(tmp_path / "history.sqlite"), "--report", str(tmp_path / "report"), *args]
    return subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=timeout)


def test_reference_generator_passes_and_writes_every_report(tmp_path):
    result = suite(tmp_path, "--generator", "reference", "--tasks", "manip-easy-0[12]", "--run-id", "ref1")
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-2000:]
    assert "btgen conformance: reference (run ref1)" in result.stdout
    data = json.loads((tmp_path / "report" / "results.json").read_text())
    overall = data["metrics"]["overall"]
    assert overall["success_rate"] == 1.0 and overall["xml_syntax"] == 1.0 and overall["action_coherency"] == 1.0
    assert {a["task"] for a in data["attempts"]} <= {"manip-easy-01", "manip-easy-02"}
    markdown = (tmp_path / "report" / "report.md").read_text()
    assert "| Success rate (SR) |" in markdown and "100.00%" in markdown
    junit = (tmp_path / "report" / "junit.xml").read_text()
    assert "<testsuite" in junit and 'failures="0"' in junit
    page = (tmp_path / "report" / "index.html").read_text()
    assert "background:#b7e4c7" in page     # nodes drawn in their final SUCCESS color


def test_failing_generator_is_recorded_not_crashed_and_gate_fails(tmp_path):
    program = tmp_path / "bad_generator.py"
    program.write_text(textwrap.dedent("""
        import json, sys
        request = json.load(sys.stdin)
        if request["task_id"].endswith("01"):
            print("not json at all")
        else:
            print(json.dumps({"candidates": [{"text": "<root BTCPP_format='4'><BehaviorTree ID='M'>"
                                                       "<AlwaysSuccess/></BehaviorTree></root>"}]}))
    """))
    gate = tmp_path / "gate.yaml"
    gate.write_text("min_success_rate: {overall: 0.5}\nmin_xml_syntax: 1.0\n")
    result = suite(tmp_path, "--generator", f"command:{sys.executable} {program}", "--tasks", "manip-easy-0[12]",
                   "--gate", str(gate), "--no-er")
    assert result.returncode == 1
    data = json.loads((tmp_path / "report" / "results.json").read_text())
    outcomes = {a["task"]: a["outcome"] for a in data["attempts"]}
    assert outcomes["manip-easy-01"] in ("generator_error", "no_xml")
    assert outcomes["manip-easy-02"] == "failed"            # a valid tree that does nothing
    assert "gate: FAILED" in result.stdout and "FAIL success rate (overall)" in result.stdout


def test_xdist_gives_the_same_results_and_resume_skips_done_work(tmp_path):
    pytest.importorskip("xdist")
    serial = suite(tmp_path, "--generator", "reference", "--tasks", "manip-easy-0*", "--run-id", "serial")
    first = json.loads((tmp_path / "report" / "results.json").read_text())
    parallel = suite(tmp_path, "--generator", "reference", "--tasks", "manip-easy-0*", "--run-id", "par", "-n", "2")
    assert serial.returncode == 0 and parallel.returncode == 0, parallel.stdout[-2000:]
    second = json.loads((tmp_path / "report" / "results.json").read_text())

    def essence(data):
        return sorted((a["task"], a["sample"], a["success"], json.dumps(a["scenarios"], sort_keys=True))
                      for a in data["attempts"])

    assert essence(first) == essence(second)
    resumed = suite(tmp_path, "--generator", "reference", "--tasks", "manip-easy-0*", "--resume", "par")
    assert resumed.returncode == 0
    compare = subprocess.run([sys.executable, "-m", "toolkit", "compare", "serial", "par", "--history",
                              str(tmp_path / "history.sqlite")], cwd=REPO, capture_output=True, text=True)
    assert compare.returncode == 0 and "regressed" not in compare.stdout


def test_mutant_command_generator_scores_the_kill_rate(tmp_path):
    """The suite, fed every mutant of two tasks through ``command:``, measures what ``task check --mutants`` does."""
    from toolkit.bench.killrate import kill_report
    from toolkit.sim.task import load_task, tasks_dir

    program = REPO / "examples" / "generators" / "mutant_generator.py"
    tasks = ("manip-easy-01", "manip-easy-05")
    reports = [kill_report(load_task(tasks_dir() / f"{task}.yaml")) for task in tasks]
    k = max(report.total for report in reports)
    result = suite(tmp_path, "--generator", f"command:{sys.executable} {program}", "--tasks",
                   "manip-easy-0[15]", "--k", str(k), "--no-er")
    assert result.returncode == 1      # mutants fail their tasks, so tests fail
    data = json.loads((tmp_path / "report" / "results.json").read_text())
    assert {a["task"] for a in data["attempts"]} == set(tasks)
    assert all(a["outcome"] != "generator_error" for a in data["attempts"])
    summary = subprocess.run([sys.executable, str(program), "--summarize", str(tmp_path / "report" / "results.json")],
                             capture_output=True, text=True, check=True).stdout
    killed = sum(len(report.killed) for report in reports)
    total = sum(report.total for report in reports)
    assert f"mutation kill rate: {killed}/{total} " in summary


def test_er_turns_on_runtime_repair_and_the_report_shows_it(tmp_path):
    """A regenerating ``command:`` generator: --er repairs the grasp slip at runtime, --no-er does not."""
    program = tmp_path / "regenerating.py"
    program.write_text(textwrap.dedent("""
        import json, sys
        request = json.load(sys.stdin)
        if request["kind"] == "repair":
            assert request["failure"]["path"].endswith("/Pick") and "slipped" in request["failure"]["reason"]
            tree = ('<root BTCPP_format="4"><BehaviorTree ID="Repair"><RetryUntilSuccessful num_attempts="3">'
                    '<Pick object="red_small"/></RetryUntilSuccessful></BehaviorTree></root>')
        else:
            tree = ('<root BTCPP_format="4"><BehaviorTree ID="MainTree"><Sequence><Pick object="red_small"/>'
                    '<Place object="red_small" target="bin_red"/></Sequence></BehaviorTree></root>')
        print(json.dumps({"candidates": [{"text": tree}]}))
    """))
    generator = f"command:{sys.executable} {program}"
    repaired = suite(tmp_path, "--generator", generator, "--tasks", "manip-hard-01", "--er", "--run-id", "er")
    assert repaired.returncode == 0, repaired.stdout[-3000:]
    data = json.loads((tmp_path / "report" / "results.json").read_text())
    [attempt] = data["attempts"]
    assert attempt["success"] and attempt["runtime_repairs"] == 1 and attempt["runtime_repairs_accepted"] == 1
    [repair] = attempt["scenarios"][0]["repairs"]
    assert repair["accepted"] and "<RetryUntilSuccessful" in repair["tree"]
    assert data["metrics"]["overall"]["runtime_repairs"] == 1
    assert "1/1 repairs spliced" in (tmp_path / "report" / "report.md").read_text()
    assert "runtime repairs" in (tmp_path / "report" / "index.html").read_text()
    plain = suite(tmp_path, "--generator", generator, "--tasks", "manip-hard-01", "--no-er", "--run-id", "no-er")
    assert plain.returncode == 1
    data = json.loads((tmp_path / "report" / "results.json").read_text())
    assert not data["attempts"][0]["success"] and data["attempts"][0]["runtime_repairs"] == 0
