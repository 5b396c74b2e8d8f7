"""The tabletop palette's primitives as stateful skills over the gantry and gripper.

Why generators: a pick is a short motion sequence (open, rise, travel, descend,
close, lift, check). Each skill writes it as a generator that sets controller
targets and yields a :class:`Wait` (a condition on the physical state and a
time budget); ``on_running`` resumes it when the condition holds. Physics never
advances inside a skill: the episode loop steps it between ticks. Every
outcome is judged on the physical state (:mod:`.scene`): a Pick whose cube
stayed on the table when the fingers rose FAILS, however the motion went.

Failure reasons go to ``node.failure_reason`` and ``sim.events``.

=================  ==========================================================
skill              FAILURE when
=================  ==========================================================
MoveArmTo          pose/place/cube unknown or missing, target out of reach,
                   motion timed out (blocked)
OpenGripper        fingers did not open in time
CloseGripper       fingers did not settle in time (closing on nothing is
                   SUCCESS, as in the palette)
Pick               cube missing, covered by another cube, out of reach, the
                   gripper holds another cube, fingers closed on nothing, or
                   the cube slipped (not lifted with the gripper)
Place              not holding the cube, target unknown, bin full, no room in
                   the zone, spot occupied, out of reach, cube did not come to
                   rest on the target (a cube target means Stack)
Stack              not holding the cube, base missing/held/itself, base
                   covered (top occupied), out of reach, the cube did not stay
                   on the base or the base moved (stack toppled)
=================  ==========================================================
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Iterator

from ...execute.nodes.base import PortError
from ...execute.skills import Skill, SkillRegistry
from ...execute.status import FAILURE, RUNNING, SUCCESS, Status
from .world import CLEARANCE, MAX_OPENING, PAD_HALF_HEIGHT, BIN_FLOOR

#: time added to every motion's budget beyond its ideal duration (ms)
MOTION_SLACK_MS = 2000.0
GRIP_TIMEOUT_MS = 2000.0
#: pause after a release or a lift before judging the outcome (ms)
SETTLE_MS = 300.0
#: how far a cube is released above a bin's rim (m)
BIN_DROP = 0.015
#: how much wider than the cube the fingers open to release it (m)
RELEASE_MARGIN = 0.02
#: how much wider than the cube the fingers open to grasp it (m)
GRASP_MARGIN = 0.03
#: a stack's base that moved more than this during a Stack toppled (m)
TOPPLE_SHIFT = 0.01


class SkillFailure(Exception):
    """Raised inside a motion generator: the skill returns FAILURE with this reason."""


@dataclass
class Wait:
    """Resume the motion when ``until()`` holds; fail after ``timeout_ms`` (or just wait that long)."""

    until: Callable[[], bool] | None
    timeout_ms: float
    what: str
    started: float = 0.0


class MotionSkill(Skill):
    """A skill whose work is a generator of :class:`Wait` steps."""

    def __init__(self, sim):
        self.sim = sim
        self.gen: Iterator[Wait] | None = None
        self.wait: Wait | None = None

    # --- life cycle -------------------------------------------------------------------------
    def on_start(self, node) -> Status:
        self.node = node
        node.failure_reason = None
        self.gen = self.motion(node)
        self.wait = None
        return self._advance()

    def on_running(self, node) -> Status:
        return self._advance()

    def on_halted(self, node) -> None:
        self.sim.arm.stop()
        self.sim.gripper.stop()
        if self.gen is not None:
            self.gen.close()
        self.gen, self.wait = None, None
        self.sim.note("halted", f"{node.registration_id} halted", node)

    def _advance(self) -> Status:
        now = self.sim.clock.now_ms()
        while True:
            wait = self.wait
            if wait is not None:
                elapsed = now - wait.started
                if wait.until is None:
                    if elapsed < wait.timeout_ms:
                        return RUNNING
                elif not wait.until():
                    if elapsed >= wait.timeout_ms:
                        return self._fail(f"timed out while {wait.what}")
                    return RUNNING
            try:
                self.wait = next(self.gen)
                self.wait.started = now
            except StopIteration:
                self.gen, self.wait = None, None
                return SUCCESS
            except SkillFailure as failure:
                return self._fail(str(failure))
            except PortError:
                self.gen, self.wait = None, None
                raise

    def _fail(self, reason: str) -> Status:
        if self.gen is not None:
            self.gen.close()
        self.gen, self.wait = None, None
        self.sim.arm.stop()
        self.sim.gripper.stop()
        self.node.failure_reason = reason
        self.sim.note("failure", f"{self.node.registration_id}: {reason}", self.node)
        return FAILURE

    def motion(self, node) -> Iterator[Wait]:  # pragma: no cover - abstract
        raise NotImplementedError

    # --- motion pieces ------------------------------------------------------------------------
    def move(self, xyz, what: str) -> Iterator[Wait]:
        sim = self.sim
        if not sim.reachable(xyz):
            raise SkillFailure(f"{_fmt(xyz)} is out of the gantry's reach")
        here = sim.arm.position()
        dist = math.dist(here, xyz)
        g = sim.world.gantry
        budget = 1000.0 * (dist / g.speed + g.speed / g.acceleration) + MOTION_SLACK_MS
        sim.arm.move_to(xyz)
        yield Wait(sim.arm.reached, budget, what)

    def travel(self, x: float, y: float, z: float, what: str) -> Iterator[Wait]:
        """Rise to the carry height, cross over, descend: never sweep low across the table."""
        sim = self.sim
        if not sim.reachable((x, y, z)):
            raise SkillFailure(f"{what}: {_fmt((x, y, z))} is out of the gantry's reach")
        cx, cy, cz = sim.arm.position()
        if math.hypot(x - cx, y - cy) > 0.003:
            safe = max(cz, z, sim.world.gantry.travel_height)
            if cz < safe - 0.002:
                yield from self.move((cx, cy, safe), f"rising before {what}")
            yield from self.move((x, y, safe), what)
        yield from self.move((x, y, z), what)

    def rise(self, what: str) -> Iterator[Wait]:
        sim = self.sim
        x, y, z = sim.arm.position()
        if z < sim.world.gantry.travel_height - 0.002:
            yield from self.move((x, y, sim.world.gantry.travel_height), what)

    def grip(self, close: bool, width: float | None = None) -> Iterator[Wait]:
        sim = self.sim
        if close:
            sim.close_gripper()
        else:
            sim.open_gripper(width)
        yield Wait(sim.gripper.settled, GRIP_TIMEOUT_MS, "closing the gripper" if close else "opening the gripper")

    def pause(self, ms: float, what: str) -> Iterator[Wait]:
        yield Wait(None, ms, what)

    # --- shared checks ------------------------------------------------------------------------
    def require_cube(self, name: str, role: str = "object") -> None:
        if name not in self.sim.world.objects:
            raise SkillFailure(f"{role} {name!r} is not an object of this world")
        if not self.sim.scene.exists(name):
            raise SkillFailure(f"{name} is not on the table (not found)")

    def require_holding(self, name: str) -> None:
        self.require_cube(name)
        held = self.sim.scene.holding()
        if held != name:
            raise SkillFailure(f"the gripper does not hold {name}" + (f" (it holds {held})" if held else ""))

    def hold_offset(self, name: str) -> float:
        """Height of the held cube's centre relative to the tool point (m)."""
        return self.sim.scene.position(name)[2] - self.sim.arm.position()[2]

    def release_at(self, name: str, x: float, y: float, bottom: float, what: str) -> Iterator[Wait]:
        """Carry the held cube over (x, y), lower its bottom to ``bottom``, let go, rise."""
        half = self.sim.scene.extents(name)[2]
        offset = self.hold_offset(name)
        tool_z = bottom + half - offset
        yield from self.rise(f"lifting {name}")
        yield from self.travel(x, y, tool_z, f"carrying {name} to {what}")
        yield from self.grip(False, 2 * self.sim.world.objects[name].half + RELEASE_MARGIN)
        yield from self.rise("withdrawing")
        yield from self.pause(SETTLE_MS, f"letting {name} settle")


def _fmt(xyz) -> str:
    return "[" + ", ".join(f"{v:.3f}" for v in xyz) + "]"


# ------------------------------------------------------------------------------ actions
class MoveArmTo(MotionSkill):
    def motion(self, node):
        sim = self.sim
        pose = node.get_input("pose")
        world = sim.world
        if pose in world.poses:
            x, y, z = world.poses[pose]
        elif pose in world.places:
            place = world.places[pose]
            x, y, z = place.x, place.y, world.gantry.travel_height
        elif pose in world.objects:
            self.require_cube(pose, "pose")
            x, y, _ = sim.scene.position(pose)
            z = max(world.gantry.travel_height, min(world.gantry.z[1], sim.scene.top(pose) + 0.1))
        else:
            raise SkillFailure(f"unknown arm pose {pose!r}")
        if not sim.reachable((x, y, z)):
            raise SkillFailure(f"pose {pose} {_fmt((x, y, z))} is out of the gantry's reach")
        yield from self.travel(x, y, z, f"moving to {pose}")


class OpenGripper(MotionSkill):
    def motion(self, node):
        yield from self.grip(False)


class CloseGripper(MotionSkill):
    def motion(self, node):
        yield from self.grip(True)
        self.sim.register_grasp()


class Pick(MotionSkill):
    def motion(self, node):
        sim = self.sim
        name = node.get_input("object")
        self.require_cube(name)
        held = sim.scene.holding()
        if held == name:
            return
        if held is not None:
            raise SkillFailure(f"the gripper already holds {held}")
        on_top = sim.scene.covered_by(name)
        if on_top:
            raise SkillFailure(f"{on_top[0]} lies on top of {name}")
        x, y, z = sim.scene.position(name)
        if sim.scene.support(name) == "floor":
            raise SkillFailure(f"{name} fell off the table, out of reach")
        ex, ey, ez = sim.scene.extents(name)
        if 2 * ey > MAX_OPENING - 0.008:
            raise SkillFailure(f"{name} lies turned too wide for the gripper")
        grasp_z = z + max(0.0, PAD_HALF_HEIGHT + CLEARANCE - ez)
        if not sim.reachable((x, y, grasp_z)):
            raise SkillFailure(f"{name} at {_fmt((x, y, z))} is out of the gantry's reach")
        yield from self.grip(False, 2 * ey + GRASP_MARGIN)
        yield from self.travel(x, y, max(sim.world.gantry.travel_height, grasp_z), f"moving over {name}")
        x, y, z = sim.scene.position(name)          # look again: it may have been nudged
        ez = sim.scene.extents(name)[2]
        grasp_z = z + max(0.0, PAD_HALF_HEIGHT + CLEARANCE - ez)
        yield from self.move((x, y, grasp_z), f"descending to {name}")
        yield from self.grip(True)
        got = sim.register_grasp()
        if got != name:
            raise SkillFailure(f"the fingers closed without grasping {name}"
                               + (f" (they hold {got})" if got else ""))
        start_z = sim.scene.position(name)[2]
        lift_to = max(sim.world.gantry.travel_height, grasp_z)
        yield from self.move((x, y, lift_to), f"lifting {name}")
        yield from self.pause(150.0, f"holding {name} up")
        lifted = sim.scene.position(name)[2] - start_z
        if sim.scene.holding() != name or lifted < 0.5 * (lift_to - grasp_z):
            raise SkillFailure(f"{name} slipped from the gripper (rose {lifted * 100:.1f} cm of "
                               f"{(lift_to - grasp_z) * 100:.1f} cm)")


class Stack(MotionSkill):
    def motion(self, node):
        yield from stack_motion(self, node.get_input("object"), node.get_input("on"))


def stack_motion(skill: MotionSkill, name: str, base: str) -> Iterator[Wait]:
    sim = skill.sim
    skill.require_holding(name)
    if base == name:
        raise SkillFailure(f"cannot stack {name} on itself")
    skill.require_cube(base, "base")
    blocker = sim.scene.covered_by(base)
    if blocker:
        raise SkillFailure(f"the top of {base} is occupied by {blocker[0]}")
    if sim.scene.support(base) in (None, "floor"):
        raise SkillFailure(f"{base} is not resting on anything to stack on")
    bx, by, _ = sim.scene.position(base)
    before = sim.scene.position(base)
    yield from skill.release_at(name, bx, by, sim.scene.top(base) + CLEARANCE, f"the top of {base}")
    after = sim.scene.position(base)
    if math.dist(before, after) > TOPPLE_SHIFT:
        raise SkillFailure(f"the stack toppled: {base} moved {math.dist(before, after) * 100:.1f} cm")
    if sim.scene.support(name) != base:
        raise SkillFailure(f"{name} did not stay on {base} (the stack toppled)")


class Place(MotionSkill):
    def motion(self, node):
        sim = self.sim
        name = node.get_input("object")
        target = node.get_input("target")
        world = sim.world
        if target in world.objects:
            yield from stack_motion(self, name, target)
            return
        self.require_holding(name)
        place = world.places.get(target)
        if place is None:
            raise SkillFailure(f"unknown place {target!r}")
        half = world.objects[name].half
        if place.kind == "bin":
            point = sim.bin_drop_point(target, half)
            if point is None:
                raise SkillFailure(f"{target} is full")
            bottom = BIN_FLOOR + place.height + BIN_DROP
        elif place.kind == "zone":
            point = sim.zone_point(target, name)
            if point is None:
                raise SkillFailure(f"no free room for {name} in {target}")
            bottom = CLEARANCE
        else:
            blocker = sim.spot_blocker(target, name)
            if blocker is not None:
                raise SkillFailure(f"{target} is occupied by {blocker}")
            point = (place.x, place.y)
            bottom = CLEARANCE
        if not sim.reachable((point[0], point[1], world.gantry.travel_height)):
            raise SkillFailure(f"{target} is out of the gantry's reach")
        yield from self.release_at(name, point[0], point[1], bottom, target)
        if not sim.scene.on(name, target):
            where = sim.scene.support(name) or "nothing"
            raise SkillFailure(f"{name} did not come to rest on {target} (it is on {where})")


# ------------------------------------------------------------------------------ conditions
def _optional(node, port: str):
    return None if node.raw_port(port) is None else node.get_input(port)


def build_registry(sim) -> SkillRegistry:
    """One registry per simulation: every skill object shares that simulation."""
    registry = SkillRegistry()
    for cls in (MoveArmTo, OpenGripper, CloseGripper, Pick, Place, Stack):
        registry.register(cls.__name__, (lambda c: (lambda: c(sim)))(cls))

    def result(ok: bool) -> Status:
        return SUCCESS if ok else FAILURE

    @registry.function("IsHolding")
    def is_holding(node):
        wanted = _optional(node, "object")
        held = sim.scene.holding()
        return result(held is not None and (wanted is None or held == wanted))

    @registry.function("IsGripperEmpty")
    def is_gripper_empty(node):
        return result(sim.scene.holding() is None)

    @registry.function("IsObjectOn")
    def is_object_on(node):
        return result(sim.scene.on(node.get_input("object"), node.get_input("target")))

    @registry.function("IsObjectVisible")
    def is_object_visible(node):
        return result(sim.sense_visible(node.get_input("object")))

    @registry.function("DetectObject")
    def detect_object(node):
        found = sim.detect(node.get_input("color"), node.get_input("size"))
        if found is None:
            node.failure_reason = "no matching object in view"
            return FAILURE
        node.set_output("object", found)
        return SUCCESS

    @registry.function("IsBinFull")
    def is_bin_full(node):
        name = node.get_input("bin")
        place = sim.world.places.get(name)
        if place is None or place.kind != "bin":
            node.failure_reason = f"{name!r} is not a bin"
            return FAILURE
        return result(len(sim.scene.bin_contents(name)) >= place.capacity)

    return registry
