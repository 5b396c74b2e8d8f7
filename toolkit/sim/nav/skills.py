"""The ``mobile_base`` palette's leaves as skills over :class:`~.simulation.NavSimulation`.

Each skill follows the executor's life cycle (:class:`toolkit.execute.skills.Skill`):
``on_start`` reads the ports and sets a target (a path for the base, a door to
open, a charge to take), ``on_running`` reads how the physics is getting on,
``on_halted`` stops what was started. None of them steps physics; the
episode loop does, between ticks. Every FAILURE is logged with its reason in
the simulation's ``state()["failures"]``, so a failed episode says *why*
(no path, path blocked by a closed door, collided with a wall, battery empty,
door jammed, out of reach, not at the dock...).

Failure modes, by skill:

* MoveTo / GoToDock: no path (or a planner_failure fault); path blocked by
  something seen on the way; collision; base not moving for 4 s; timed out;
  battery empty; another motion skill took the base.
* ComputePathToPose: no path, planner fault, unknown planner. Instant.
* FollowPath: the input is not a path; then as MoveTo. A new path on the
  blackboard (a replanning PipelineSequence) is picked up while running; on
  a blocked path it stops and waits ``REPLAN_GRACE`` seconds for one before
  failing, as a controller does while the planner catches up.
* Spin / BackUp: timed out, collision (backing into a wall), battery empty.
* Charge: not at the dock; halted. OpenDoor: out of reach, jammed (after
  trying for 1.5 s). DetectObject: the object is not in view (missing,
  elsewhere, behind a wall, or a false-negative fault).
"""

from __future__ import annotations

import math
from functools import partial

from ...execute.skills import Skill, SkillRegistry
from ...execute.status import FAILURE, RUNNING, SUCCESS, Status
from .motion import CONTROLLERS, BackUpMotion, PathMotion, SpinMotion
from .simulation import DOOR_OPEN_TIME, OBJECT_TOLERANCE

#: FollowPath stops this long on a blocked path, waiting for a replanned one, before it fails (s)
REPLAN_GRACE = 1.5
#: palette node name -> skill class; each class is built with the simulation
SKILLS: dict[str, type] = {}


def skill(name: str):
    def register(cls):
        SKILLS[name] = cls
        return cls

    return register


def registry_for(sim) -> SkillRegistry:
    registry = SkillRegistry()
    for name, cls in SKILLS.items():
        registry.register(name, partial(cls, sim))
    return registry


class NavSkill(Skill):
    def __init__(self, sim):
        self.sim = sim

    def fail(self, node, reason: str) -> Status:
        self.sim.note_failure(node, reason)
        node.failure_reason = reason      # read by the tracer and the runtime validator's failure record
        return FAILURE


class Instant(NavSkill):
    """A leaf that answers within its tick (conditions, planning, costmap clearing)."""

    def on_start(self, node) -> Status:
        return self.answer(node)

    def on_running(self, node) -> Status:
        return self.answer(node)

    def answer(self, node) -> Status:  # pragma: no cover - abstract
        raise NotImplementedError


class _Motion(NavSkill):
    """Shared by the skills that hand the base a motion and wait for its outcome."""

    motion = None

    def begin(self, motion) -> Status:
        self.motion = self.sim.start_motion(motion)
        return RUNNING

    def on_running(self, node) -> Status:
        motion = self.motion
        if motion is None:
            return self.fail(node, "no motion in progress")
        if motion.done:
            self.sim.stop_motion(motion)
            self.sim.note_visit()
            self.motion = None
            return SUCCESS
        if motion.failure is not None:
            self.sim.stop_motion(motion)
            self.motion = None
            return self.fail(node, motion.failure)
        return RUNNING

    def on_halted(self, node) -> None:
        self.sim.stop_motion(self.motion)
        self.motion = None

    def can_drive(self, node) -> str | None:
        if self.sim.battery.empty:
            return "battery empty"
        return None


# --------------------------------------------------------------------------- driving
@skill("MoveTo")
class MoveTo(_Motion):
    def goal(self, node) -> str:
        return str(node.get_input("location"))

    def on_start(self, node) -> Status:
        goal = self.goal(node)
        problem = self.can_drive(node)
        if problem:
            return self.fail(node, problem)
        points, why = self.sim.plan(goal, "AStar")
        if points is None:
            return self.fail(node, f"no path to {goal}: {why}")
        robot = self.sim.world.robot
        return self.begin(PathMotion(points, "PurePursuit", robot.max_speed, robot.max_turn_rate,
                                     self.sim.now_s(), goal))


@skill("GoToDock")
class GoToDock(MoveTo):
    def goal(self, node) -> str:
        return "dock"


@skill("ComputePathToPose")
class ComputePathToPose(Instant):
    def answer(self, node) -> Status:
        goal = str(node.get_input("goal"))
        planner_id = str(node.get_input("planner_id"))
        points, why = self.sim.plan(goal, planner_id)
        if points is None:
            return self.fail(node, f"no path to {goal}: {why}")
        node.set_output("path", points)
        return SUCCESS


def as_path(value) -> tuple[tuple[float, float], ...] | None:
    """A path from the blackboard: (x, y) pairs, or BT.CPP-style text ``"x,y;x,y"``."""
    if isinstance(value, str):
        try:
            value = [tuple(float(v) for v in part.split(",")) for part in value.split(";") if part.strip()]
        except ValueError:
            return None
    try:
        points = tuple((float(p[0]), float(p[1])) for p in value if len(p) == 2)
    except (TypeError, ValueError, IndexError):
        return None
    if len(points) < 1 or len(points) != len(value) or not all(math.isfinite(c) for p in points for c in p):
        return None
    return points if len(points) > 1 else points * 2


@skill("FollowPath")
class FollowPath(_Motion):
    def on_start(self, node) -> Status:
        raw = node.get_input("path")
        path = as_path(raw)
        if path is None:
            return self.fail(node, f"path is not a planned path: {str(raw)[:60]!r}")
        controller = str(node.get_input("controller_id"))
        if controller not in CONTROLLERS:
            return self.fail(node, f"unknown controller_id {controller!r}")
        problem = self.can_drive(node)
        if problem:
            return self.fail(node, problem)
        self.raw = raw
        robot = self.sim.world.robot
        return self.begin(PathMotion(path, controller, robot.max_speed, robot.max_turn_rate, self.sim.now_s(),
                                     replan_grace=REPLAN_GRACE))

    def on_running(self, node) -> Status:
        motion = self.motion
        if motion is not None and motion.active:
            raw = node.input_or("path", self.raw)
            if raw is not self.raw and raw != self.raw:
                path = as_path(raw)
                if path is None:
                    self.sim.stop_motion(motion)
                    self.motion = None
                    return self.fail(node, "the path on the blackboard is no longer a path")
                self.raw = raw
                motion.replace_path(path, self.sim.now_s())
        return super().on_running(node)


@skill("Spin")
class Spin(_Motion):
    def on_start(self, node) -> Status:
        angle = float(node.get_input("spin_dist"))
        problem = self.can_drive(node)
        if problem:
            return self.fail(node, problem)
        _, _, yaw = self.sim.pose()
        return self.begin(SpinMotion(yaw, angle, self.sim.world.robot.max_turn_rate, self.sim.now_s()))


@skill("BackUp")
class BackUp(_Motion):
    def on_start(self, node) -> Status:
        distance = float(node.get_input("backup_dist"))
        speed = float(node.get_input("backup_speed"))
        if distance <= 0 or speed <= 0:
            return self.fail(node, "backup_dist and backup_speed must be positive")
        problem = self.can_drive(node)
        if problem:
            return self.fail(node, problem)
        x, y, _ = self.sim.pose()
        speed = min(speed, self.sim.world.robot.max_speed)
        return self.begin(BackUpMotion(x, y, distance, speed, self.sim.now_s()))


@skill("Wait")
class Wait(NavSkill):
    def on_start(self, node) -> Status:
        seconds = float(node.get_input("wait_duration"))
        self.until = self.sim.clock.now_ms() + max(0.0, seconds) * 1000.0
        return self.on_running(node)

    def on_running(self, node) -> Status:
        return SUCCESS if self.sim.clock.now_ms() >= self.until else RUNNING


@skill("ClearEntireCostmap")
class ClearEntireCostmap(Instant):
    def answer(self, node) -> Status:
        self.sim.clear_costmap()
        return SUCCESS


# --------------------------------------------------------------------------- battery
@skill("IsBatteryLow")
class IsBatteryLow(Instant):
    def answer(self, node) -> Status:
        return SUCCESS if self.sim.battery.level < float(node.get_input("min_battery")) else FAILURE


@skill("Charge")
class Charge(NavSkill):
    def on_start(self, node) -> Status:
        if not self.sim.docked():
            return self.fail(node, f"not at the dock ({self.sim.distance_to('dock'):.1f} m away)")
        if self.sim.battery.full:
            return SUCCESS
        self.sim.charging = True
        return RUNNING

    def on_running(self, node) -> Status:
        if not self.sim.docked():
            self.sim.charging = False
            return self.fail(node, "left the dock while charging")
        if not self.sim.charging:
            return self.fail(node, "charging was interrupted by a motion")
        if self.sim.battery.full:
            self.sim.charging = False
            return SUCCESS
        return RUNNING

    def on_halted(self, node) -> None:
        self.sim.charging = False


# --------------------------------------------------------------------------- doors
@skill("IsDoorOpen")
class IsDoorOpen(Instant):
    def answer(self, node) -> Status:
        door = str(node.get_input("door"))
        if door not in self.sim.world.doors:
            return self.fail(node, f"{door!r} is not a door of {self.sim.world.name}")
        reading = self.sim.sense("IsDoorOpen", self.sim.door_open[door])
        self.sim.costmap.learn_door(door, closed=not reading)
        return SUCCESS if reading else FAILURE


@skill("OpenDoor")
class OpenDoor(NavSkill):
    def on_start(self, node) -> Status:
        door = str(node.get_input("door"))
        sim = self.sim
        if door not in sim.world.doors:
            return self.fail(node, f"{door!r} is not a door of {sim.world.name}")
        self.door = door
        if sim.door_open[door]:
            return SUCCESS
        distance = sim.door_distance(door)
        reach = sim.world.robot.reach
        if distance > reach:
            return self.fail(node, f"door {door} is out of reach ({distance:.1f} m away, reach {reach:g} m)")
        self.give_up = sim.now_s() + DOOR_OPEN_TIME
        if door not in sim.jammed:
            sim.start_opening(door)
        return RUNNING

    def on_running(self, node) -> Status:
        sim, door = self.sim, self.door
        if sim.door_open[door]:
            return SUCCESS
        if door in sim.jammed and sim.now_s() >= self.give_up:
            sim.costmap.learn_door(door, closed=True)
            return self.fail(node, f"door {door} is jammed")
        return RUNNING

    def on_halted(self, node) -> None:
        self.sim.opening.discard(getattr(self, "door", None))


# --------------------------------------------------------------------------- objects and goals
@skill("DetectObject")
class DetectObject(Instant):
    def answer(self, node) -> Status:
        name = str(node.get_input("object"))
        sim = self.sim
        if name not in sim.world.boxes:
            return self.fail(node, f"{name!r} is not an object of {sim.world.name}")
        if not sim.sense("DetectObject", sim.object_seen(name)):
            return self.fail(node, f"{name} is not in view")
        x, y = sim.boxes[name]
        where = sim.object_location(name) or sim.world.nearest_location(x, y)
        sim.found[name] = where
        sim.known_at[name] = where
        node.set_output("location", where)
        return SUCCESS


@skill("IsObjectAt")
class IsObjectAt(Instant):
    def answer(self, node) -> Status:
        name, place = str(node.get_input("object")), str(node.get_input("location"))
        sim = self.sim
        if name not in sim.world.boxes or place not in sim.world.locations:
            return self.fail(node, f"unknown object {name!r} or location {place!r}")
        loc = sim.world.locations[place]
        if sim.sees_point(loc.x, loc.y, sim.world.robot.detect_range):
            where = sim.boxes[name]
            truth = where is not None and math.hypot(where[0] - loc.x, where[1] - loc.y) <= OBJECT_TOLERANCE \
                and sim.object_seen(name)
            reading = sim.sense("IsObjectAt", truth)
            if reading:
                sim.found[name] = place
                sim.known_at[name] = place
            elif sim.known_at.get(name) == place:
                del sim.known_at[name]
            return SUCCESS if reading else FAILURE
        return SUCCESS if sim.known_at.get(name) == place else FAILURE


@skill("GoalReached")
class GoalReached(Instant):
    def answer(self, node) -> Status:
        goal = str(node.get_input("goal"))
        if goal not in self.sim.world.locations:
            return FAILURE
        return SUCCESS if self.sim.distance_to(goal) <= self.sim.world.tolerance else FAILURE


@skill("IsStuck")
class IsStuck(Instant):
    """SUCCESS while the base sits where its last motion ended blocked, collided, stalled or timed out.

    It turns FAILURE again once the base has moved 0.25 m away (a BackUp or a new route).
    """

    def answer(self, node) -> Status:
        return SUCCESS if self.sim.stuck_at is not None else FAILURE
