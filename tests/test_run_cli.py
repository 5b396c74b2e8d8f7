"""``btgen run`` and the episode runner: goals on the final physical state, determinism, errors."""

from __future__ import annotations

import json

import pytest

from toolkit.cli import main
from toolkit.sim.episode import run_episode
from toolkit.sim.task import load_task

from .conftest import REPO

TASKS = REPO / "specs" / "tasks"


def run_cli(capsys, *argv) -> tuple[int, dict | None, str]:
    code = main(["run", *map(str, argv), "--quiet"])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if out.strip() else None), err


def test_reference_tree_succeeds_and_reports_the_goal(capsys):
    code, result, _ = run_cli(capsys, TASKS / "reference" / "manip-easy-01.xml", "--task", TASKS / "manip-easy-01.yaml")
    assert code == 0 and result["success"] and result["outcome"] == "finished"
    assert [p["ok"] for p in result["goal"]] == [True, True]
    assert "red_small" in result["final_state"]["bins"]["bin_red"]
    assert result["ticks"] > 10 and result["sim_seconds"] > 1 and result["wall_seconds"] > 0


def test_wrong_tree_fails_with_the_failing_predicate(capsys, tmp_path):
    wrong = tmp_path / "wrong.xml"
    wrong.write_text('<root BTCPP_format="4"><BehaviorTree ID="Main"><Sequence><Pick object="red_small"/>'
                     '<Place object="red_small" target="bin_blue"/></Sequence></BehaviorTree></root>')
    code, result, _ = run_cli(capsys, wrong, "--task", TASKS / "manip-easy-01.yaml")
    assert code == 1 and not result["success"] and result["root_status"] == "SUCCESS"
    assert result["goal"][0] == {"predicate": "in", "args": {"object": "red_small", "bin": "bin_red"}, "ok": False}


def test_fault_needs_the_retry(capsys, tmp_path):
    """manip-hard-01 slips the first grasp: the easy tree fails, the reference recovers."""
    easy = TASKS / "reference" / "manip-easy-01.xml"
    code, result, _ = run_cli(capsys, easy, "--task", TASKS / "manip-hard-01.yaml")
    assert code == 1 and result["outcome"] == "tree_failed"
    assert result["failures"][0]["name"] == "Pick" and "slip" in (result["failures"][0]["reason"] or "")
    code, result, _ = run_cli(capsys, TASKS / "reference" / "manip-hard-01.xml", "--task", TASKS / "manip-hard-01.yaml")
    assert code == 0 and result["failures"][0]["recovered"]


def test_same_tree_task_and_seed_give_identical_results():
    task = load_task(TASKS / "manip-hard-01.yaml")
    tree = (TASKS / "reference" / "manip-hard-01.xml").read_text()
    first = run_episode(tree, task, seed=4).deterministic_json()
    second = run_episode(tree, task, seed=4).deterministic_json()
    assert json.dumps(first, sort_keys=True) == json.dumps(second, sort_keys=True)


def test_invalid_tree_is_reported_not_run(capsys, tmp_path):
    bad = tmp_path / "bad.xml"
    bad.write_text('<root BTCPP_format="4"><BehaviorTree ID="Main"><Pick object="purple_cube"/></BehaviorTree></root>')
    code, result, _ = run_cli(capsys, bad, "--task", TASKS / "manip-easy-01.yaml")
    assert code == 1 and result["outcome"] == "invalid_tree" and result["ticks"] == 0
    assert result["diagnostics"][0]["code"] == "V104"


def test_task_mistakes_are_diagnostics(capsys, tmp_path):
    task = tmp_path / "task.yaml"
    task.write_text("id: t\ndomain: manipulation\nworld: tabletop\npalette: tabletop_manipulator\n"
                    "description: x\ngoal: {all: []}\nlimts: {ticks: 3}\n")
    code, result, err = run_cli(capsys, TASKS / "reference" / "manip-easy-01.xml", "--task", task)
    assert code == 2 and result is None
    assert "P002" in err and "limts" in err and "P006" in err and "Traceback" not in err


def test_render_png(capsys, tmp_path):
    pytest.importorskip("mujoco")
    png = tmp_path / "final.png"
    try:
        code, result, _ = run_cli(capsys, TASKS / "reference" / "manip-easy-01.xml", "--task",
                                  TASKS / "manip-easy-01.yaml", "--render", png)
    except Exception as exc:  # no OpenGL backend on this machine
        pytest.skip(f"rendering unavailable: {exc}")
    assert code == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("task_file", sorted(TASKS.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_task_reference_tree_succeeds(task_file):
    """Each shipped task is solvable: its reference uses only the offered actions, meets the structural
    requirements and reaches the goal in every scenario."""
    from toolkit.palette import find_palette
    from toolkit.sim.world import load_world
    from toolkit.verify.validator import ValidationOptions, validate_text

    task = load_task(task_file)
    tree = task.reference_path().read_text()
    palette = find_palette(task.palette).bind(load_world(task.world).bindings())
    report = validate_text(tree, palette, options=ValidationOptions(actions=set(task.actions)))
    assert report.valid, [d.format() for d in report.errors]
    from toolkit.bench.run import run_task
    from toolkit.bench.structure import check_structure
    from toolkit.tree.parse import parse_document

    assert all(check.ok for check in check_structure(parse_document(tree), task.structure))
    outcome = run_task(tree, task, seed=0)
    assert outcome.success, [(name, e.outcome, e.goal) for name, e in zip(outcome.scenarios, outcome.episodes)
                             if not e.success]
