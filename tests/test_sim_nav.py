"""The navigation simulator: worlds compile, skills drive physics, faults make easy trees fail.

Each capability the benchmark relies on (waypoints in order, a door fallback,
recharging, recovering from a blocked corridor) is checked both ways: a
hand-written correct tree reaches its goal, and a plausible wrong one (wrong
order, no fallback, no recharge, no recovery) does not. Episodes use the same
loop as the episode runner: tick once, then 50 ms of physics.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from toolkit.errors import BtgenError
from toolkit.execute.build import build_tree_from_text
from toolkit.execute.status import FAILURE, SUCCESS
from toolkit.palette import find_palette
from toolkit.sim.base import SimError
from toolkit.sim.world import load_world, shipped_worlds, worlds_dir
from toolkit.verify.validator import validate_text
from toolkit.yamlspec import load_yaml_file

mujoco = pytest.importorskip("mujoco")

NAV_WORLDS = [name for name in shipped_worlds()
              if load_yaml_file(worlds_dir() / f"{name}.yaml").get("domain") == "navigation"]
TICK_MS = 50


@pytest.fixture(scope="module")
def worlds():
    return {name: load_world(name) for name in NAV_WORLDS}


@pytest.fixture(scope="module")
def palette():
    return find_palette("mobile_base")


def xml(body: str) -> str:
    return ('<root BTCPP_format="4" main_tree_to_execute="Main">\n<BehaviorTree ID="Main">\n'
            + textwrap.dedent(body).strip() + "\n</BehaviorTree>\n</root>\n")


def episode(world, palette, tree_xml, initial=None, faults=(), seed=0, limit_s=120.0):
    """Validate the tree against the world's bound palette, then run it to the end."""
    bound = palette.bind(world.bindings())
    report = validate_text(tree_xml, bound)
    assert report.valid, [d.format() for d in report.errors]
    sim = world.simulation(initial, faults, seed)
    tree = build_tree_from_text(tree_xml, bound, skills=sim.skills(), clock=sim.clock)
    tree.robot_position = sim.robot_position
    status = None
    while sim.clock.now_s() < limit_s:
        status = tree.tick_once()
        if status is SUCCESS or status is FAILURE:
            break
        sim.step(TICK_MS)
    return sim, status


def goal_holds(sim, goal: dict) -> bool:
    from toolkit.sim.goals import evaluate_goal

    return evaluate_goal(goal, sim).ok


# --------------------------------------------------------------------------- worlds
@pytest.mark.parametrize("name", NAV_WORLDS)
def test_world_compiles_and_binds_the_palette(name, worlds, palette):
    world = worlds[name]
    model = mujoco.MjModel.from_xml_string(world.mjcf())
    assert model.nu == 3 and model.nmocap == len(world.doors)
    names = world.bindings()
    assert "dock" in names["location"] and names["door"] and names["object"]
    bound = palette.bind(names)
    for location in names["location"]:
        assert validate_text(xml(f'<MoveTo location="{location}"/>'), bound).valid
    bad = validate_text(xml('<MoveTo location="nowhere"/>'), bound)
    assert not bad.valid and "V104" in bad.codes()
    door, thing = names["door"][0], names["object"][0]
    assert validate_text(xml(f'<Sequence><OpenDoor door="{door}"/><DetectObject object="{thing}"/></Sequence>'),
                         bound).valid
    # a fault scenario compiles too: a blocked corridor is a real obstacle in the scene
    faults = [{"kind": "corridor_blocked", "corridor": c} for c in world.corridors]
    blocked = mujoco.MjModel.from_xml_string(world.mjcf(faults=faults))
    assert blocked.ngeom == model.ngeom + len(world.corridors)


def test_every_palette_leaf_has_a_skill(worlds, palette):
    sim = worlds["warehouse"].simulation()
    leaves = {n for n, node in palette.nodes.items() if node.kind in ("action", "condition")}
    assert leaves <= set(sim.skills().names())


def test_world_mistakes_are_reported_with_lines(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(textwrap.dedent("""\
        domain: navigation
        size: [10, 8]
        colour: red
        shelves:
          s1: {center: [5, 5], size: [2, 1]}
        dock: [1, 1]
        locations:
          inside: [5, 5]
          off: [12, 5]
          "two words": [2, 2]
        boxes:
          b1: {at: nowhere}
        """))
    with pytest.raises(BtgenError) as caught:
        load_world(path)
    found = {(d.code, d.line) for d in caught.value.diagnostics}
    assert ("P002", 3) in found            # unknown key
    assert ("P006", 8) in found            # location inside a shelf
    assert ("P006", 9) in found            # off the floor
    assert ("P005", 10) in found           # not a port value
    assert ("P006", 12) in found           # box at an unknown location
    assert all(d.file == str(path) for d in caught.value.diagnostics)


@pytest.mark.parametrize("initial, faults, words", [
    ({}, [{"kind": "door_jamed", "door": "door_a"}], "did you mean 'door_jammed'"),
    ({}, [{"kind": "door_jammed", "door": "door_b"}], "not a door"),
    ({}, [{"kind": "door_jammed"}], "needs the argument 'door'"),
    ({}, [{"kind": "battery_low", "level": 1.5}], "between 0 and 1"),
    ({}, [{"kind": "planner_failure", "count": 0}], "count must be"),
    ({}, [{"kind": "corridor_blocked", "corridor": "north_passage", "when": 3}], "unknown argument 'when'"),
    ({"robot": "kitchen"}, [], "not a location"),
    ({"doors": {"door_a": "ajar"}}, [], "open or closed"),
    ({"weather": "rain"}, [], "unknown key 'weather'"),
])
def test_bad_initial_state_or_fault_is_a_sim_error(worlds, initial, faults, words):
    with pytest.raises(SimError, match=words):
        worlds["warehouse"].simulation(initial, faults)


# --------------------------------------------------------------------------- capabilities
PATROL = "<Sequence>{}</Sequence>"
DOOR_WITH_FALLBACK = """
    <Fallback>
      <Sequence>
        <MoveTo location="door_a_west"/>
        <Fallback>
          <IsDoorOpen door="door_a"/>
          <OpenDoor door="door_a"/>
        </Fallback>
        <MoveTo location="packing"/>
      </Sequence>
      <MoveTo location="packing"/>
    </Fallback>"""
DOOR_WITHOUT_FALLBACK = """
    <Sequence>
      <MoveTo location="door_a_west"/>
      <Fallback>
        <IsDoorOpen door="door_a"/>
        <OpenDoor door="door_a"/>
      </Fallback>
      <MoveTo location="packing"/>
    </Sequence>"""
RECHARGE_FIRST = """
    <Sequence>
      <Fallback>
        <Inverter><IsBatteryLow min_battery="0.5"/></Inverter>
        <Sequence><GoToDock/><Charge/></Sequence>
      </Fallback>
      <MoveTo location="packing"/>
    </Sequence>"""
RECOVERY = """
    <RecoveryNode number_of_retries="2">
      <Sequence>
        <ComputePathToPose goal="{goal}" path="{{path}}" planner_id="{planner}"/>
        <FollowPath path="{{path}}"/>
      </Sequence>
      <ClearEntireCostmap/>
    </RecoveryNode>"""
REPLANNING = """
    <PipelineSequence>
      <RateController hz="1">
        <ComputePathToPose goal="{goal}" path="{{path}}"/>
      </RateController>
      <FollowPath path="{{path}}" controller_id="Stanley"/>
    </PipelineSequence>"""
NO_RECOVERY = """
    <Sequence>
      <ComputePathToPose goal="{goal}" path="{{path}}"/>
      <FollowPath path="{{path}}"/>
    </Sequence>"""


def moves(*locations: str) -> str:
    return PATROL.format("".join(f'<MoveTo location="{loc}"/>' for loc in locations))


CASES = {
    "waypoints_in_order": dict(
        world="office", goal={"visited": {"locations": ["room_101", "meeting", "kitchen"], "ordered": True}},
        good=moves("room_101", "meeting", "kitchen"), bad=moves("meeting", "room_101", "kitchen")),
    "door_jammed_fallback": dict(
        world="warehouse", goal={"at": "packing"}, faults=[{"kind": "door_jammed", "door": "door_a"}],
        good=DOOR_WITH_FALLBACK, bad=DOOR_WITHOUT_FALLBACK),
    "door_closed_open_it": dict(
        world="warehouse", goal={"all": [{"at": "packing"}, {"door_open": "door_a"}]},
        faults=[{"kind": "door_closed", "door": "door_a"}],
        good=DOOR_WITH_FALLBACK, bad=moves("packing")),
    "battery_recharge": dict(
        world="warehouse", initial={"robot": "shelf_a"}, faults=[{"kind": "battery_low", "level": 0.15}],
        goal={"all": [{"at": "packing"}, {"battery_above": 0.3}]}, good=RECHARGE_FIRST, bad=moves("packing")),
    "blocked_corridor_recovery": dict(
        world="warehouse", initial={"robot": "staging"},
        faults=[{"kind": "corridor_blocked", "corridor": "north_passage"}], goal={"at": "loading"},
        good=RECOVERY.format(goal="loading", planner="Dijkstra"), bad=NO_RECOVERY.format(goal="loading")),
    "blocked_hallway_replanning": dict(
        world="office", faults=[{"kind": "corridor_blocked", "corridor": "hall_east"}], goal={"at": "kitchen"},
        good=REPLANNING.format(goal="kitchen"), bad=moves("kitchen")),
}


@pytest.mark.parametrize("case", list(CASES))
def test_correct_tree_reaches_the_goal_and_wrong_tree_does_not(case, worlds, palette):
    spec = CASES[case]
    world = worlds[spec["world"]]
    initial, faults = spec.get("initial"), spec.get("faults", ())
    sim, status = episode(world, palette, xml(spec["good"]), initial, faults)
    assert status is SUCCESS, sim.state()["failures"]
    assert goal_holds(sim, spec["goal"]), sim.state()
    assert sim.collisions == 0
    sim, status = episode(world, palette, xml(spec["bad"]), initial, faults)
    assert not (status is SUCCESS and goal_holds(sim, spec["goal"])), sim.state()


def test_failures_say_why(worlds, palette):
    world = worlds["warehouse"]
    sim, status = episode(world, palette, xml(moves("packing")), faults=[{"kind": "door_closed", "door": "door_a"}])
    assert status is FAILURE
    assert "door door_a is closed" in sim.state()["failures"][-1]["reason"]
    assert sim.state()["costmap"]["closed_doors"] == ["door_a"]
    sim, status = episode(world, palette, xml(moves("packing")), {"robot": "shelf_a"},
                          [{"kind": "battery_low", "level": 0.15}])
    assert status is FAILURE and sim.state()["failures"][-1]["reason"] == "battery empty"
    assert sim.state()["battery"] == 0.0 and not goal_holds(sim, {"at": "packing"})


def test_same_tree_and_seed_give_the_same_state(worlds, palette):
    spec = CASES["blocked_corridor_recovery"]
    tree = xml(spec["good"])
    faults = spec["faults"] + [{"kind": "battery_drain_spike", "factor": 1.5}]
    first, _ = episode(worlds["warehouse"], palette, tree, spec["initial"], faults, seed=7)
    second, _ = episode(worlds["warehouse"], palette, tree, spec["initial"], faults, seed=7)
    assert first.state() == second.state()
    assert first.state()["faults"][1]["after_m"] == second.state()["faults"][1]["after_m"]


# --------------------------------------------------------------------------- skills and faults
def test_motion_skills_and_stuck(worlds, palette):
    world = worlds["warehouse"]
    tree = xml("""
        <Sequence>
          <Spin spin_dist="1.57"/>
          <Fallback>
            <BackUp backup_dist="1.5" backup_speed="0.3"/>
            <IsStuck/>
          </Fallback>
          <IsStuck/>
          <MoveTo location="shelf_a"/>
          <Inverter><IsStuck/></Inverter>
          <Wait wait_duration="2.0"/>
          <GoalReached goal="shelf_a"/>
        </Sequence>""")
    sim, status = episode(world, palette, tree)
    assert status is SUCCESS, sim.state()["failures"]
    failures = sim.state()["failures"]
    assert len(failures) == 1 and failures[0]["skill"] == "BackUp"
    assert failures[0]["reason"].startswith("collided with")       # backed into the south wall
    assert sim.state()["robot"]["location"] == "shelf_a"


def test_charge_needs_the_dock_and_fills_the_battery(worlds, palette):
    world = worlds["warehouse"]
    sim, status = episode(world, palette, xml("<Charge/>"), {"robot": "shelf_a", "battery": 0.5})
    assert status is FAILURE and "not at the dock" in sim.state()["failures"][0]["reason"]
    sim, status = episode(world, palette, xml("<Sequence><GoToDock/><Charge/></Sequence>"),
                          {"robot": "shelf_a", "battery": 0.5})
    assert status is SUCCESS and sim.state()["battery"] == 1.0
    assert goal_holds(sim, {"all": [{"returned_to_dock": True}, {"at_dock": True}, {"battery_above": 0.99}]})


def test_open_door_needs_reach(worlds, palette):
    sim, status = episode(worlds["warehouse"], palette, xml('<OpenDoor door="door_a"/>'),
                          faults=[{"kind": "door_closed", "door": "door_a"}])
    assert status is FAILURE and "out of reach" in sim.state()["failures"][0]["reason"]


def test_objects_detection_and_faults(worlds, palette):
    world = worlds["warehouse"]
    find = xml("""
        <Sequence>
          <MoveTo location="shelf_c"/>
          <RetryUntilSuccessful num_attempts="3">
            <DetectObject object="box_2" location="{where}"/>
          </RetryUntilSuccessful>
          <IsObjectAt object="box_2" location="{where}"/>
        </Sequence>""")
    sim, status = episode(world, palette, find, faults=[{"kind": "sensor_false_negative", "count": 2,
                                                         "sensor": "DetectObject"}])
    assert status is SUCCESS and len(sim.state()["failures"]) == 2
    assert goal_holds(sim, {"object_found": {"object": "box_2", "location": "shelf_c"}})
    sim, status = episode(world, palette, find, faults=[{"kind": "object_missing", "object": "box_2"}])
    assert status is FAILURE and not goal_holds(sim, {"object_found": "box_2"})
    moved = xml("""
        <Sequence>
          <MoveTo location="shelf_c"/>
          <Inverter><IsObjectAt object="box_2" location="shelf_c"/></Inverter>
          <MoveTo location="shelf_d"/>
          <DetectObject object="box_2" location="{where}"/>
        </Sequence>""")
    sim, status = episode(world, palette, moved, faults=[{"kind": "object_displaced", "object": "box_2",
                                                          "to": "shelf_d"}])
    assert status is SUCCESS and sim.state()["found"] == {"box_2": "shelf_d"}


def test_planner_failure_fault_and_planners(worlds, palette):
    world = worlds["warehouse"]
    retry = xml('<RetryUntilSuccessful num_attempts="3"><MoveTo location="shelf_a"/></RetryUntilSuccessful>')
    sim, status = episode(world, palette, retry, faults=[{"kind": "planner_failure", "count": 2}])
    assert status is SUCCESS and sim.planner_calls == 3
    sim, status = episode(world, palette, xml(moves("shelf_a")), faults=[{"kind": "planner_failure"}])
    assert status is FAILURE
    # both planners find paths of the same (optimal) cost; A* explores less of the map
    costs = {}
    for planner_id in ("AStar", "Dijkstra"):
        sim = world.simulation()
        path, why = sim.plan("packing", planner_id)
        assert path and not why and path[-1] == (18.5, 1.5)
        costs[planner_id] = (round(sim.planner.last_cost, 9), sim.planner.expanded)
    assert costs["AStar"][0] == costs["Dijkstra"][0]
    assert costs["AStar"][1] < costs["Dijkstra"][1]
    assert sim.plan("packing", "Bogus")[0] is None


def test_goal_predicates(worlds, palette):
    sim, _ = episode(worlds["office"], palette, xml(moves("room_101", "meeting")))
    assert sim.check("visited", ["room_101", "meeting"])
    assert not sim.check("visited", ["meeting", "room_101"])
    assert sim.check("visited", {"locations": ["meeting", "room_101"], "ordered": False})
    assert sim.check("at", "meeting") and sim.check("at", {"location": "meeting"})
    assert not sim.check("at_dock", True) and sim.check("at_dock", False)
    assert not sim.check("returned_to_dock", True)
    assert sim.check("battery_above", 0.5) and sim.check("no_collision", True)
    for predicate, args in [("at", "nowhere"), ("battery_above", 2), ("visited", {"places": []}),
                            ("object_found", "unicorn"), ("teleported", True)]:
        with pytest.raises(SimError):
            sim.check(predicate, args)


# --------------------------------------------------------------------------- rendering
RENDER = """
import sys
import mujoco
try:                                    # is offscreen rendering available at all?
    mujoco.Renderer(mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>"), 8, 8).close()
except Exception as exc:
    print(exc, file=sys.stderr)
    sys.exit(77)
import numpy as np
import imageio.v2 as imageio
from toolkit.sim.world import load_world
sim = load_world("warehouse").simulation(faults=[{"kind": "corridor_blocked", "corridor": "north_passage"}])
sim.step(200)
frame = sim.render(320, 240)
assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
assert frame.std() > 5, "blank frame"
imageio.imwrite(sys.argv[1], frame)
"""


def test_render_png(tmp_path):
    png = tmp_path / "warehouse.png"
    env = dict(os.environ, MUJOCO_GL="osmesa", PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    done = subprocess.run([sys.executable, "-c", RENDER, str(png)], env=env, capture_output=True, text=True,
                          timeout=120)
    if done.returncode == 77:
        pytest.skip(f"offscreen rendering unavailable: {done.stderr.strip()[-200:]}")
    assert done.returncode == 0, done.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
