"""The tabletop manipulation simulation: world spec, skills over friction-grasp physics, goals, faults.

Every capability is shown twice: a correct hand-written BT.CPP v4 tree reaches
its goal, and a plausible wrong tree (wrong order, a missing step, no retry
under a fault) does not. Episodes are short (a few simulated seconds each) so
the whole file runs in well under a minute on two cores.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "osmesa")   # must precede the first import of mujoco

import json
import struct
import zlib

import pytest

mujoco = pytest.importorskip("mujoco")

from toolkit.errors import BtgenError
from toolkit.execute.build import build_tree_from_text
from toolkit.execute.status import FAILURE, SUCCESS
from toolkit.palette import find_palette
from toolkit.sim.base import SimError
from toolkit.sim.manip.world import TableWorld, load
from toolkit.sim.world import load_world
from toolkit.verify.validator import validate_text
from toolkit.yamlspec import load_yaml_text


@pytest.fixture(scope="module")
def world() -> TableWorld:
    return load_world("tabletop")


@pytest.fixture(scope="module")
def palette(world):
    return find_palette("tabletop_manipulator").bind(world.bindings())


def bt(body: str) -> str:
    return f'<root BTCPP_format="4">\n<BehaviorTree ID="Main">\n{body}\n</BehaviorTree>\n</root>\n'


def run(world, palette, body: str, initial=None, faults=(), seed=0, limit_s=90.0):
    """The episode loop in miniature: tick, then 50 ms of physics, until the root finishes."""
    xml = bt(body)
    report = validate_text(xml, palette)
    assert report.valid, [d.format() for d in report.diagnostics]
    sim = world.simulation(initial or {}, list(faults), seed)
    tree = build_tree_from_text(xml, palette, skills=sim.skills(), clock=sim.clock)
    status = None
    while sim.clock.now_s() < limit_s:
        status = tree.tick_once()
        if status in (SUCCESS, FAILURE):
            break
        sim.step(50)
    return status, sim


def failures(sim) -> list[str]:
    return [e["message"] for e in sim.events if e["kind"] == "failure"]


FOUR = {"objects": ["red_small", "red_large", "blue_medium", "blue_large"]}


# --------------------------------------------------------------------------- world spec
def test_world_loads_compiles_and_binds(world):
    assert world.domain == "manipulation"
    model = mujoco.MjModel.from_xml_string(world.mjcf())
    assert model.nu == 5                          # x, y, z and two fingers
    assert model.opt.timestep == pytest.approx(0.002)
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and model.opt.impratio == pytest.approx(10)
    names = world.bindings()
    assert set(names) == {"object", "place", "arm_pose"}
    assert {"red_small", "green_medium", "blue_large", "yellow_small"} <= set(names["object"])
    assert {"bin_red", "zone_a", "spot_1", "red_small"} <= set(names["place"])
    assert names["arm_pose"][:2] == ["home", "ready"] and "bin_blue" in names["arm_pose"]
    sizes = {world.objects[n].edge for n in names["object"]}
    assert sizes == {0.03, 0.04, 0.05}


def test_bindings_validate_the_palette(world, palette):
    good = bt('<Sequence><MoveArmTo pose="ready"/><Pick object="red_small"/>'
              '<IsObjectOn object="red_small" target="blue_large"/><Place object="red_small" target="bin_red"/>'
              '<DetectObject color="blue" size="large" object="{cube}"/><Stack object="{cube}" on="red_large"/>'
              '<IsBinFull bin="bin_red"/></Sequence>')
    assert validate_text(good, palette).valid
    for wrong in ('<Pick object="purple_cube"/>', '<MoveArmTo pose="kitchen"/>',
                  '<Place object="red_small" target="shelf"/>', '<DetectObject color="pink" object="{c}"/>'):
        report = validate_text(bt(wrong), palette)
        assert not report.valid and "V104" in report.codes(), wrong


def test_every_palette_node_has_a_skill(world, palette):
    sim = world.simulation({"objects": ["red_small"]})
    assert set(palette.nodes) <= set(sim.skills().names())


def test_world_mistakes_are_reported_with_lines():
    text = """world: t
domain: manipulation
places:
  bin_a: {kind: bin, at: [0.29, 0.15], colour: red}
  far: {kind: spot, at: [2.0, 0.0]}
objects:
  c1: {color: purple, size: small, at: bin_a}
  c2: {color: red, size: huge, at: bin_a}
  c3: {color: red, size: small, at: nowhere}
"""
    with pytest.raises(BtgenError) as caught:
        load(load_yaml_text(text, "w.yaml"), "w.yaml")
    found = {(d.code, d.line) for d in caught.value.diagnostics}
    assert {("P002", 4), ("P006", 5), ("P006", 7), ("P006", 8), ("P006", 9)} <= found
    assert all(d.file == "w.yaml" for d in caught.value.diagnostics)


def test_bad_initial_states_and_faults_are_refused(world):
    cases = [
        ({"positions": {"red_small": "spot_2"}}, [], "cannot both start at spot"),
        ({"colours": {}}, [], "unknown initial key"),
        ({"objects": ["red_smal"]}, [], "unknown object"),
        ({}, [{"kind": "gravity_flip"}], "unknown fault kind"),
        ({}, [{"kind": "grasp_slip", "object": "red_small", "attempt": 0}], "positive integer"),
        ({}, [{"kind": "grasp_slip"}], "missing argument 'object'"),
        ({}, [{"kind": "object_missing", "object": "red_small", "when": 3}], "unknown argument"),
    ]
    for initial, faults, message in cases:
        with pytest.raises(SimError, match=message):
            world.simulation(initial, faults)


def test_initial_overrides_and_spawn_faults(world):
    sim = world.simulation({"objects": {"red_small": "bin_red", "blue_large": "zone_b", "green_medium": "blue_large"},
                            "arm": "ready"})
    state = sim.state()
    assert set(state["objects"]) == {"red_small", "blue_large", "green_medium"}
    assert state["bins"]["bin_red"] == ["red_small"]
    assert state["zones"]["zone_b"] == ["blue_large"] and state["stacks"] == [["blue_large", "green_medium"]]
    assert state["gripper"]["position"] == pytest.approx([0.0, 0.0, 0.15], abs=0.003)
    missing = world.simulation({}, [{"kind": "object_missing", "object": "red_small"}])
    assert "red_small" not in missing.state()["objects"] and missing.state()["missing"] == ["red_small"]
    start = world.simulation({}).state()["objects"]["yellow_small"]["position"]
    moved = [world.simulation({}, [{"kind": "object_displaced", "object": "yellow_small"}], seed)
             .state()["objects"]["yellow_small"]["position"] for seed in (1, 1, 2)]
    assert moved[0] == moved[1] != moved[2]
    assert abs(((moved[0][0] - start[0]) ** 2 + (moved[0][1] - start[1]) ** 2) ** 0.5 - 0.05) < 0.005


# --------------------------------------------------------------------------- pick and place
PICK_PLACE = '<Sequence><Pick object="red_small"/><Place object="red_small" target="bin_red"/></Sequence>'


def test_pick_and_place_reaches_the_goal(world, palette):
    status, sim = run(world, palette, PICK_PLACE, FOUR)
    assert status is SUCCESS, failures(sim)
    assert sim.check("in", {"object": "red_small", "bin": "bin_red"})
    assert sim.check("on", {"object": "red_small", "target": "bin_red"})
    assert sim.check("holding_nothing", True)
    assert sim.state()["grasps"]["red_small"] == 1


def test_place_without_pick_fails(world, palette):
    status, sim = run(world, palette, '<Place object="red_small" target="bin_red"/>', FOUR)
    assert status is FAILURE and "does not hold red_small" in failures(sim)[0]
    assert not sim.check("in", {"object": "red_small", "bin": "bin_red"})


def test_same_tree_and_seed_give_the_same_state(world, palette):
    faults = [{"kind": "object_displaced", "object": "red_small", "distance": 0.03}]
    first = run(world, palette, PICK_PLACE, FOUR, faults, seed=7)[1].state()
    second = run(world, palette, PICK_PLACE, FOUR, faults, seed=7)[1].state()
    assert json.dumps(first, sort_keys=True) == json.dumps(second, sort_keys=True)


def test_out_of_reach_and_missing_cubes_fail(world, palette):
    status, sim = run(world, palette, '<Pick object="red_small"/>', {"objects": {"red_small": "corner"}})
    assert status is FAILURE and "out of the gantry's reach" in failures(sim)[0]
    status, sim = run(world, palette, '<Sequence><DetectObject color="red" size="small" object="{c}"/>'
                                      '<Pick object="{c}"/></Sequence>', FOUR,
                      [{"kind": "object_missing", "object": "red_small"}])
    assert status is FAILURE and sim.clock.now_ms() == 0
    status, sim = run(world, palette, '<MoveArmTo pose="corner"/>', FOUR)
    assert status is FAILURE


def test_halting_a_pick_stops_the_gantry(world, palette):
    status, sim = run(world, palette, '<Timeout msec="400"><Pick object="red_large"/></Timeout>', FOUR)
    assert status is FAILURE
    here = sim.arm.position()
    sim.step(1000)
    there = sim.arm.position()
    # it brakes within speed^2 / (2 acceleration) plus the servo's lag, then stays put
    assert sum((a - b) ** 2 for a, b in zip(here, there)) ** 0.5 < 0.06
    assert not sim.arm.moving() and sim.arm.speed_now() < 0.005
    red_large = sim.state()["objects"]["red_large"]["position"]
    assert abs(there[0] - red_large[0]) > 0.05      # it never got over the cube


# --------------------------------------------------------------------------- grasp slip
def test_grasp_slip_fails_a_pick_without_retry(world, palette):
    slip = [{"kind": "grasp_slip", "object": "red_small", "attempt": 1}]
    status, sim = run(world, palette, PICK_PLACE, FOUR, slip)
    assert status is FAILURE and "slipped" in failures(sim)[0]
    assert sim.check("on", {"object": "red_small", "target": "spot_1"})      # it never left the table
    assert not sim.check("in", {"object": "red_small", "bin": "bin_red"})


def test_retry_around_pick_survives_a_first_grasp_slip(world, palette):
    slip = [{"kind": "grasp_slip", "object": "red_small", "attempt": 1}]
    body = ('<Sequence><RetryUntilSuccessful num_attempts="3"><Pick object="red_small"/></RetryUntilSuccessful>'
            '<Place object="red_small" target="bin_red"/></Sequence>')
    status, sim = run(world, palette, body, FOUR, slip)
    assert status is SUCCESS, failures(sim)
    assert sim.check("in", {"object": "red_small", "bin": "bin_red"})
    assert sim.state()["grasps"]["red_small"] == 2


# --------------------------------------------------------------------------- stacking and reordering
THREE = {"objects": ["red_large", "green_medium", "blue_medium", "yellow_small"]}
STACK = ('<Sequence><Pick object="green_medium"/><Stack object="green_medium" on="red_large"/>'
         '<Pick object="yellow_small"/><Stack object="yellow_small" on="green_medium"/>'
         '<MoveArmTo pose="home"/></Sequence>')


def test_stack_of_three_reaches_the_goal(world, palette):
    status, sim = run(world, palette, STACK, THREE)
    assert status is SUCCESS, failures(sim)
    assert sim.check("stack", ["red_large", "green_medium", "yellow_small"])
    assert sim.check("arm_at", "home") and sim.check("holding_nothing", True)


def test_stack_in_the_wrong_order_misses_the_goal(world, palette):
    wrong = ('<Sequence><Pick object="yellow_small"/><Stack object="yellow_small" on="green_medium"/>'
             '<Pick object="green_medium"/><Stack object="green_medium" on="red_large"/></Sequence>')
    status, sim = run(world, palette, wrong, THREE)
    assert status is FAILURE and "lies on top of green_medium" in failures(sim)[0]
    assert not sim.check("stack", ["red_large", "green_medium", "yellow_small"])
    occupied = ('<Sequence><Pick object="green_medium"/><Stack object="green_medium" on="red_large"/>'
                '<Pick object="yellow_small"/><Stack object="yellow_small" on="red_large"/></Sequence>')
    status, sim = run(world, palette, occupied, THREE)
    assert status is FAILURE and "occupied by green_medium" in failures(sim)[0]


def test_reordering_a_stack(world, palette):
    initial = {"objects": ["red_large", "green_medium", "yellow_small"],
               "positions": {"green_medium": "red_large", "yellow_small": "green_medium"}}
    body = ('<Sequence><Pick object="yellow_small"/><Place object="yellow_small" target="spot_2"/>'
            '<Pick object="green_medium"/><Stack object="green_medium" on="yellow_small"/>'
            '<Pick object="red_large"/><Place object="red_large" target="green_medium"/></Sequence>')
    status, sim = run(world, palette, body, initial)
    assert status is SUCCESS, failures(sim)
    assert sim.check("stack", ["yellow_small", "green_medium", "red_large"])
    assert sim.check("on", {"object": "yellow_small", "target": "spot_2"})


# --------------------------------------------------------------------------- sorting
def _sort_loop(color: str, target: str) -> str:
    return (f'<Repeat num_cycles="2"><Sequence><DetectObject color="{color}" object="{{cube}}"/>'
            f'<Pick object="{{cube}}"/><Place object="{{cube}}" target="{target}"/></Sequence></Repeat>')


BY_COLOR = {"property": "color", "bins": {"red": "bin_red", "blue": "bin_blue"}}


def test_sort_by_colour_reaches_the_goal(world, palette):
    body = f'<Sequence>{_sort_loop("red", "bin_red")}{_sort_loop("blue", "bin_blue")}</Sequence>'
    status, sim = run(world, palette, body, FOUR)
    assert status is SUCCESS, failures(sim)
    assert sim.check("sorted_by", BY_COLOR)
    assert sorted(sim.state()["bins"]["bin_red"]) == ["red_large", "red_small"]
    detect_all = ('<Sequence><Repeat num_cycles="4"><Sequence><DetectObject object="{c}"/></Sequence></Repeat>'
                  '</Sequence>')
    assert run(world, palette, detect_all, FOUR)[0] is SUCCESS


def test_sort_ignoring_colour_misses_the_goal(world, palette):
    body = f'<Sequence>{_sort_loop("any", "bin_red")}{_sort_loop("any", "bin_blue")}</Sequence>'
    status, sim = run(world, palette, body, FOUR)
    assert status is SUCCESS                # the tree "worked" ...
    assert not sim.check("sorted_by", BY_COLOR)   # ... but the cubes are not sorted
    with pytest.raises(SimError):
        sim.check("sorted_by", {"property": "weight", "bins": {}})
    with pytest.raises(SimError):
        sim.check("levitating", {})


def test_bin_capacity_and_sensor_false_negatives(world, palette):
    status, sim = run(world, palette, '<IsBinFull bin="bin_red"/>', {"objects": {
        "red_small": "bin_red", "red_large": "bin_red", "blue_medium": "bin_red", "yellow_small": "bin_red"}})
    assert status is SUCCESS
    miss = [{"kind": "sensor_false_negative", "object": "red_small", "calls": 1}]
    assert run(world, palette, '<IsObjectVisible object="red_small"/>', FOUR, miss)[0] is FAILURE
    retried = ('<RetryUntilSuccessful num_attempts="2"><IsObjectVisible object="red_small"/>'
               '</RetryUntilSuccessful>')
    assert run(world, palette, retried, FOUR, miss)[0] is SUCCESS
    # the detector misses red_small once and reports the next red cube instead
    status, sim = run(world, palette, '<Sequence><DetectObject color="red" object="{c}"/>'
                                      '<Pick object="{c}"/></Sequence>', FOUR, miss)
    assert status is SUCCESS and sim.check("holding", "red_large")


# --------------------------------------------------------------------------- rendering
def _png(rgb) -> bytes:
    height, width, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[row].tobytes() for row in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def test_render_png(world, tmp_path):
    sim = world.simulation(FOUR)
    try:
        frame = sim.render(320, 240, camera="overview")
    except Exception as exc:  # no GL backend on this machine
        pytest.skip(f"offscreen rendering unavailable: {exc}")
    assert frame.shape == (240, 320, 3) and frame.dtype.name == "uint8"
    path = tmp_path / "tabletop.png"
    path.write_bytes(_png(frame))
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 2000
    red = (frame[..., 0] > 150) & (frame[..., 1] < 80) & (frame[..., 2] < 80)
    blue = (frame[..., 2] > 150) & (frame[..., 0] < 80)
    assert red.sum() > 50 and blue.sum() > 50      # the red bin and cubes, the blue bin and cubes
