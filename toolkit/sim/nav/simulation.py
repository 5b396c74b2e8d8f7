"""The navigation simulation: a planar base in MuJoCo, its sensors, battery, doors and map.

:class:`NavSimulation` owns the MuJoCo model compiled from the world and the
scenario (doors in their start state, blocked corridors filled, boxes
placed). Physics only advances in :meth:`Simulation.step`, which calls
:meth:`NavSimulation.control` before every physics step; that is where the
active :class:`~.motion.Motion` is turned into actuator commands, the battery
drains with the distance just driven, a charging battery fills, doors slide,
contacts are checked for collisions and, ten times per simulated second, the
robot perceives: doors and corridor blockers within ``sensor_range`` and in
line of sight go into the costmap, arrivals at named locations are logged,
and the active path is checked against what is now known to be blocked.

The skills (:mod:`.skills`) read and command this object; goal predicates
(:mod:`.predicates`) read :meth:`state`-level facts through :meth:`check`.
"""

from __future__ import annotations

import math
from typing import Any

from ..base import Simulation
from .battery import Battery
from .costmap import Costmap
from .geometry import Rect, RectSet
from .motion import Motion
from .planner import Planner

PERCEPTION_PERIOD_S = 0.1
#: a location is *visited* when the robot is within tolerance and slower than this (m/s)
VISIT_SPEED = 0.1
#: the robot has *left* the dock once it was this far from it (m)
LEFT_DOCK = 1.0
#: seconds an OpenDoor takes to slide a door open, or to give up on a jammed one
DOOR_OPEN_TIME = 1.5
#: an object counts as *at* a location within this distance of it (m)
OBJECT_TOLERANCE = 1.0
MAX_FAILURE_LOG = 100


class NavSimulation(Simulation):
    def __init__(self, world, scenario, seed: int = 0):
        super().__init__(world, seed)
        import mujoco

        self.scenario = scenario
        self.model = mujoco.MjModel.from_xml_string(world.render_mjcf(scenario))
        self.data = mujoco.MjData(self.model)
        self.timestep_ms = float(self.model.opt.timestep) * 1000.0
        model = self.model
        joint = lambda name: model.joint(name)  # noqa: E731
        self._qx, self._qy, self._qyaw = (int(joint(n).qposadr[0]) for n in ("base_x", "base_y", "base_yaw"))
        self._vx, self._vy, self._vyaw = (int(joint(n).dofadr[0]) for n in ("base_x", "base_y", "base_yaw"))
        self._ax, self._ay, self._ayaw = (model.actuator(n).id for n in ("drive_x", "drive_y", "drive_yaw"))
        robot_body = model.body("robot").id
        self._robot_geoms = {g for g in range(model.ngeom) if model.geom_bodyid[g] == robot_body}
        self._x0, self._y0 = scenario.robot[0], scenario.robot[1]
        self.data.qpos[self._qyaw] = scenario.robot[2]
        self._door_mocap = {name: int(model.body_mocapid[model.body(f"door_{name}").id]) for name in world.doors}
        mujoco.mj_forward(model, self.data)

        robot = world.robot
        self.door_open = dict(scenario.doors_open)
        self.jammed = set(scenario.jammed)
        self.door_progress = {name: 1.0 if is_open else 0.0 for name, is_open in self.door_open.items()}
        self.opening: set[str] = set()
        self.boxes = dict(scenario.boxes)
        self.blocked = list(scenario.blocked)
        self.battery = Battery(scenario.battery, robot.battery.drain_per_m, robot.battery.charge_per_s,
                               scenario.drain_factor, scenario.drain_after_m)
        self.costmap = Costmap(world)
        self.planner = Planner(self.costmap)
        self.planner_failures_left = scenario.planner_failures
        self.false_negatives = dict(scenario.false_negatives)

        self.motion: Motion | None = None
        self.charging = False
        self.visited: list[str] = [scenario.start_location] if scenario.start_location else []
        #: objects ever detected (name -> where), and where the robot now believes each one is
        self.found: dict[str, str | None] = {}
        self.known_at: dict[str, str] = {}
        self.left_dock = False
        self.collisions = 0
        self.planner_calls = 0
        self.failures: list[dict] = []
        #: set when a motion ended blocked, collided or stalled; cleared once the base has moved on
        self.stuck_at: tuple[float, float] | None = None
        self._steps = 0
        self._perceive_every = max(1, int(round(PERCEPTION_PERIOD_S * 1000.0 / self.timestep_ms)))
        self._last_xy = (self._x0, self._y0)
        self._static = RectSet(world.static_rects())
        self._skills = None
        self._perceive()

    # --- pose ----------------------------------------------------------------------
    def pose(self) -> tuple[float, float, float]:
        q = self.data.qpos
        return self._x0 + float(q[self._qx]), self._y0 + float(q[self._qy]), float(q[self._qyaw])

    def speed(self) -> float:
        v = self.data.qvel
        return math.hypot(float(v[self._vx]), float(v[self._vy]))

    def robot_position(self) -> tuple[float, float]:
        x, y, _ = self.pose()
        return x, y

    def now_s(self) -> float:
        return float(self.data.time)

    def distance_to(self, name: str) -> float:
        loc = self.world.locations[name]
        x, y, _ = self.pose()
        return math.hypot(loc.x - x, loc.y - y)

    def current_location(self) -> str | None:
        x, y, _ = self.pose()
        return self.world.nearest_location(x, y, self.world.tolerance)

    def docked(self) -> bool:
        return self.distance_to("dock") <= self.world.tolerance

    # --- the control hook (every physics step) -------------------------------------------
    def control(self) -> None:
        data = self.data
        x, y, yaw = self.pose()
        moved = math.hypot(x - self._last_xy[0], y - self._last_xy[1])
        self._last_xy = (x, y)
        self.battery.drive(moved)
        dt = self.timestep_ms / 1000.0
        self._steps += 1
        if self.charging and self.docked():
            self.battery.charge(dt)
        if self.opening:
            self._animate_doors(dt)
        if data.ncon:
            self._check_contacts()
        if self._steps % self._perceive_every == 0:
            self._perceive()
        v = w = 0.0
        motion = self.motion
        if motion is not None and motion.active:
            now = float(data.time)
            if self.battery.empty:
                motion.fail("battery empty")
            elif now > motion.deadline:
                motion.fail(f"timed out after {now - motion.started:.1f} s", stuck=True)
            else:
                motion.yaw_rate = float(data.qvel[self._vyaw])
                v, w = motion.command(x, y, yaw, self.speed(), now)
        if motion is not None and motion.stuck and not motion.noted:
            motion.noted = True        # blocked, collided, stalled or timed out: IsStuck until it moves on
            self.stuck_at = (x, y)
        ctrl = data.ctrl
        ctrl[self._ax] = v * math.cos(yaw)
        ctrl[self._ay] = v * math.sin(yaw)
        ctrl[self._ayaw] = w

    def _check_contacts(self) -> None:
        """A collision is a contact the base is being driven into (touching and leaving is not)."""
        motion = self.motion
        if motion is None or not motion.active:
            return
        contact = self.data.contact
        ctrl = self.data.ctrl
        vx, vy = float(ctrl[self._ax]), float(ctrl[self._ay])
        for k in range(self.data.ncon):
            g1, g2 = int(contact.geom1[k]), int(contact.geom2[k])
            mine1, mine2 = g1 in self._robot_geoms, g2 in self._robot_geoms
            if mine1 == mine2:
                continue
            normal = contact.frame[k]          # first row: from geom1 towards geom2
            sign = 1.0 if mine1 else -1.0
            if sign * (vx * normal[0] + vy * normal[1]) > 0.05:
                other = g2 if mine1 else g1
                self.collisions += 1
                name = self.model.geom(other).name or f"geom {other}"
                motion.fail(f"collided with {name}", stuck=True)
                return

    def _animate_doors(self, dt: float) -> None:
        for name in sorted(self.opening):
            progress = min(1.0, self.door_progress[name] + dt / DOOR_OPEN_TIME)
            self.door_progress[name] = progress
            door = self.world.doors[name]
            dx, dy = door.slide
            self.data.mocap_pos[self._door_mocap[name]][:2] = (door.rect.cx + progress * dx,
                                                                door.rect.cy + progress * dy)
            if progress >= 1.0:
                self.opening.discard(name)
                self.door_open[name] = True
                self.costmap.learn_door(name, closed=False)

    # --- perception ---------------------------------------------------------------------
    def _blockers(self, exclude: str | None = None) -> RectSet:
        rects = [self.world.doors[n].rect for n, is_open in self.door_open.items() if not is_open and n != exclude]
        rects += [self.world.corridors[n].rect for n in self.blocked if n != exclude]
        return RectSet(rects)

    def sees(self, rect: Rect, exclude: str | None, reach: float) -> bool:
        """Is part of ``rect`` within ``reach`` and in line of sight (walls, shelves, shut doors block)?"""
        x, y, _ = self.pose()
        if float(rect.distance(x, y)) > reach:
            return False
        c, s = math.cos(rect.yaw), math.sin(rect.yaw)
        targets = [(rect.cx, rect.cy), rect.nearest_point(x, y)]
        for frac in (-0.8, -0.4, 0.4, 0.8):
            targets.append((rect.cx + frac * rect.hx * c, rect.cy + frac * rect.hx * s))
        extra = self._blockers(exclude)
        return any(self._static.ray_clear((x, y), t, extra=extra) for t in targets
                   if math.hypot(t[0] - x, t[1] - y) <= reach + 0.5 * max(rect.hx, rect.hy))

    def sees_point(self, px: float, py: float, reach: float) -> bool:
        x, y, _ = self.pose()
        if math.hypot(px - x, py - y) > reach:
            return False
        # a box on a shelf is seen over the shelf it stands on
        statics = RectSet([r for r in self.world.static_rects() if not r.contains(px, py)])
        return statics.ray_clear((x, y), (px, py), extra=self._blockers())

    def _perceive(self) -> None:
        x, y, _ = self.pose()
        reach = self.world.robot.sensor_range
        for name, door in self.world.doors.items():
            if self.sees(door.rect, name, reach):
                self.costmap.learn_door(name, closed=not self.door_open[name])
        for name in self.blocked:
            if name not in self.costmap.blocked_corridors and self.sees(self.world.corridors[name].rect, name, reach):
                self.costmap.learn_blocked(name)
        if self.motion is not None:
            self.motion.check_blocked(self.costmap, reach, self.now_s())
        if self.stuck_at is not None and math.hypot(x - self.stuck_at[0], y - self.stuck_at[1]) > 0.25:
            self.stuck_at = None
        if not self.left_dock and self.distance_to("dock") > LEFT_DOCK:
            self.left_dock = True
        self.note_visit()

    def note_visit(self) -> None:
        if self.speed() >= VISIT_SPEED:
            return
        here = self.current_location()
        if here is not None and (not self.visited or self.visited[-1] != here):
            self.visited.append(here)

    def clear_costmap(self) -> None:
        """ClearEntireCostmap, then the sensors' next update re-marks what is still in view."""
        self.costmap.clear()
        self._perceive()

    # --- services the skills use ------------------------------------------------------------
    def start_motion(self, motion: Motion) -> Motion:
        previous = self.motion
        if previous is not None and previous.active:
            previous.fail("another skill took over the base")
        self.motion = motion
        self.charging = False
        return motion

    def stop_motion(self, motion: Motion | None) -> None:
        if motion is not None and self.motion is motion:
            if motion.active:
                motion.fail("halted")
            self.motion = None

    def plan(self, goal: str, planner_id: str = "AStar"):
        """``(points, "")`` from the robot to a named location, or ``(None, reason)``."""
        self.planner_calls += 1
        if goal not in self.world.locations:
            return None, f"{goal!r} is not a location of {self.world.name}"
        if self.planner_failures_left > 0:
            self.planner_failures_left -= 1
            return None, "the planner failed (planner_failure fault)"
        loc = self.world.locations[goal]
        x, y, _ = self.pose()
        return self.planner.plan((x, y), (loc.x, loc.y), planner_id)

    def sense(self, sensor: str, truth: bool) -> bool:
        """A sensor reading: the truth, unless a false-negative fault eats a positive one."""
        if truth and self.false_negatives.get(sensor, 0) > 0:
            self.false_negatives[sensor] -= 1
            return False
        return truth

    def door_distance(self, name: str) -> float:
        x, y, _ = self.pose()
        return float(self.world.doors[name].rect.distance(x, y))

    def start_opening(self, name: str) -> None:
        self.opening.add(name)

    def object_seen(self, name: str) -> bool:
        where = self.boxes.get(name)
        return where is not None and self.sees_point(where[0], where[1], self.world.robot.detect_range)

    def object_location(self, name: str) -> str | None:
        where = self.boxes.get(name)
        if where is None:
            return None
        return self.world.nearest_location(where[0], where[1], OBJECT_TOLERANCE)

    def note_failure(self, node, reason: str) -> None:
        if len(self.failures) < MAX_FAILURE_LOG:
            self.failures.append({"time_s": round(self.now_s(), 3), "node": node.path,
                                  "skill": node.registration_id, "reason": reason})

    # --- the Simulation contract ------------------------------------------------------------
    def skills(self):
        if self._skills is None:
            from .skills import registry_for

            self._skills = registry_for(self)
        return self._skills

    def check(self, predicate: str, args: Any) -> bool:
        from .predicates import check

        return check(self, predicate, args)

    def render(self, width: int = 640, height: int = 480, camera: str | None = "overview"):
        return super().render(width, height, camera)

    def state(self) -> dict[str, Any]:
        x, y, yaw = self.pose()
        boxes = {}
        for name, where in self.boxes.items():
            if where is None:
                boxes[name] = {"present": False, "found": name in self.found}
            else:
                boxes[name] = {"present": True, "x": _r(where[0]), "y": _r(where[1]),
                               "location": self.object_location(name), "found": name in self.found}
        return {
            "time_s": _r(self.now_s()),
            "robot": {"x": _r(x), "y": _r(y), "yaw": _r(math.atan2(math.sin(yaw), math.cos(yaw))),
                      "speed": _r(self.speed()), "location": self.current_location()},
            "visited": list(self.visited),
            "battery": _r(self.battery.level),
            "charging": self.charging,
            "docked": self.docked(),
            "odometer_m": _r(self.battery.odometer),
            "doors": {name: {"open": self.door_open[name], "jammed": name in self.jammed}
                      for name in self.world.doors},
            "boxes": boxes,
            "found": dict(self.found),
            "blocked_corridors": list(self.blocked),
            "costmap": {"closed_doors": sorted(self.costmap.closed_doors),
                        "blocked_corridors": sorted(self.costmap.blocked_corridors)},
            "collisions": self.collisions,
            "planner_calls": self.planner_calls,
            "failures": [dict(f) for f in self.failures],
            "faults": [dict(f) for f in self.scenario.faults],
        }


def _r(value: float) -> float:
    return round(float(value), 4)
