"""What the base is doing: one :class:`Motion` at a time, asked for a velocity every physics step.

Skills never move the robot themselves. A motion skill (MoveTo, FollowPath,
Spin, BackUp...) hands a Motion to the simulation in ``on_start``; the
simulation's ``control()`` asks it for a forward speed and a yaw rate at every
physics step, and the skill's ``on_running`` only reads the motion's outcome.
A motion ends ``done`` or with a failure reason (blocked, collided, timed
out, not moving, battery empty), which the skill turns into FAILURE: a base
that cannot get there never reports SUCCESS.

Path tracking offers Nav2's two classic controllers for ``controller_id``:
pure pursuit (steer towards a point a fixed distance ahead on the path) and
Stanley (heading error plus a cross-track term). Both command a unicycle
(forward speed and yaw rate), rotate in place when the path turns behind
them, and slow down to stop on the goal.
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import wrap_angle

CONTROLLERS = ("PurePursuit", "Stanley")
#: the path is resampled at this spacing for tracking and for the blocked-path check (m)
SPACING = 0.1
LOOKAHEAD = 0.5
GOAL_TOLERANCE = 0.1
STOPPED_SPEED = 0.05
#: a moving motion fails when the base has not moved this far ...
STALL_DISTANCE = 0.1
#: ... for this long (s)
STALL_TIME = 4.0
ROTATE_IN_PLACE = 0.9


class Motion:
    """Base class: ``command`` returns ``(v, w)``; ``done`` / ``failure`` say how it ended."""

    kind = "motion"

    def __init__(self, now: float, timeout: float):
        self.started = now
        self.deadline = now + timeout
        self.done = False
        self.failure: str | None = None
        self.stuck = False
        self.noted = False
        #: the base's yaw rate, set by the simulation before each command
        self.yaw_rate = 0.0

    @property
    def active(self) -> bool:
        return not self.done and self.failure is None

    def fail(self, reason: str, stuck: bool = False) -> None:
        if self.active:
            self.failure = reason
            self.stuck = stuck

    def command(self, x: float, y: float, yaw: float, speed: float, now: float) -> tuple[float, float]:
        raise NotImplementedError

    def check_blocked(self, costmap, sensor_range: float, now: float) -> None:
        """Called at the perception rate: fail if what lies ahead is now known to be blocked."""


class PathMotion(Motion):
    """Drive along a path to its last point (MoveTo, GoToDock, FollowPath)."""

    kind = "path"

    def __init__(self, points, controller_id: str, max_speed: float, max_turn: float, now: float,
                 goal_name: str | None = None, replan_grace: float = 0.0):
        self.controller_id = controller_id
        #: when the path ahead is blocked, stop and wait this long for a replanned path before failing
        self.replan_grace = replan_grace
        self.blocked_since: float | None = None
        self.blocked_reason = ""
        self.max_speed = max_speed
        self.max_turn = max_turn
        self.goal_name = goal_name
        self.settling = False
        self._set_path(points)
        super().__init__(now, 10.0 + 3.0 * self.length / max_speed)
        self.anchor: tuple[float, float] | None = None
        self.anchor_time = now

    def _set_path(self, points) -> None:
        self.points = tuple(points)
        xs, ys = [float(points[0][0])], [float(points[0][1])]
        for (ax, ay), (bx, by) in zip(points, points[1:]):
            seg = math.hypot(bx - ax, by - ay)
            count = max(1, int(math.ceil(seg / SPACING)))
            for k in range(1, count + 1):
                xs.append(ax + (bx - ax) * k / count)
                ys.append(ay + (by - ay) * k / count)
        self.px, self.py = np.array(xs), np.array(ys)
        steps = np.hypot(np.diff(self.px), np.diff(self.py))
        self.s = np.concatenate([[0.0], np.cumsum(steps)])
        self.length = float(self.s[-1])
        self.i = 0

    def replace_path(self, points, now: float) -> None:
        """A replanned path (FollowPath's input changed): track it, keep the time budget."""
        self._set_path(points)
        self.settling = False
        self.blocked_since = None
        self.deadline = max(self.deadline, now + 10.0 + 3.0 * self.length / self.max_speed)

    @property
    def end(self) -> tuple[float, float]:
        return float(self.px[-1]), float(self.py[-1])

    def _progress(self, x: float, y: float) -> None:
        hi = min(len(self.px), self.i + 40)
        window = (self.px[self.i:hi] - x) ** 2 + (self.py[self.i:hi] - y) ** 2
        self.i += int(np.argmin(window))

    def command(self, x, y, yaw, speed, now):
        if self.blocked_since is not None:
            if now - self.blocked_since >= self.replan_grace:
                self.fail(self.blocked_reason, stuck=True)
            self.anchor_time = now
            return 0.0, 0.0
        if self.anchor is None or math.hypot(x - self.anchor[0], y - self.anchor[1]) > STALL_DISTANCE:
            self.anchor, self.anchor_time = (x, y), now
        elif now - self.anchor_time > STALL_TIME and not self.settling:
            self.fail(f"the base has not moved for {STALL_TIME:g} s", stuck=True)
            return 0.0, 0.0
        ex, ey = self.end
        dist_end = math.hypot(ex - x, ey - y)
        self._progress(x, y)
        near_end = self.length - self.s[self.i] < LOOKAHEAD * 2
        if self.settling or (dist_end < GOAL_TOLERANCE and near_end):
            self.settling = True
            if speed < STOPPED_SPEED:
                self.done = True
            return 0.0, 0.0
        if self.controller_id == "Stanley" and not (self.length - self.s[self.i] < LOOKAHEAD):
            v, w = self._stanley(x, y, yaw)
        else:
            v, w = self._pure_pursuit(x, y, yaw)
        v = min(v, max(0.08, 1.0 * dist_end))
        return v, w

    def _pure_pursuit(self, x, y, yaw):
        target = self.s[self.i] + LOOKAHEAD
        k = int(np.searchsorted(self.s, target))
        k = min(k, len(self.px) - 1)
        tx, ty = float(self.px[k]), float(self.py[k])
        alpha = wrap_angle(math.atan2(ty - y, tx - x) - yaw)
        if abs(alpha) > ROTATE_IN_PLACE:
            return 0.0, max(-self.max_turn, min(self.max_turn, 2.5 * alpha))
        distance = max(math.hypot(tx - x, ty - y), 1e-3)
        v = self.max_speed * (1.0 - 0.6 * abs(alpha) / ROTATE_IN_PLACE)
        w = v * 2.0 * math.sin(alpha) / distance
        if abs(w) > self.max_turn:
            v *= self.max_turn / abs(w)
            w = math.copysign(self.max_turn, w)
        return v, w

    def _stanley(self, x, y, yaw):
        i = min(self.i, len(self.px) - 2)
        tx, ty = self.px[i + 1] - self.px[i], self.py[i + 1] - self.py[i]
        norm = math.hypot(tx, ty) or 1.0
        tx, ty = tx / norm, ty / norm
        cross = tx * (y - self.py[i]) - ty * (x - self.px[i])      # > 0: robot left of the path
        heading = wrap_angle(math.atan2(ty, tx) - yaw)
        if abs(heading) > ROTATE_IN_PLACE:
            return 0.0, max(-self.max_turn, min(self.max_turn, 2.5 * heading))
        steer = heading - math.atan2(2.0 * cross, 0.5 * self.max_speed + 0.1)
        w = max(-self.max_turn, min(self.max_turn, 2.5 * steer))
        v = self.max_speed * max(0.2, math.cos(steer))
        return v, w

    def check_blocked(self, costmap, sensor_range, now):
        if not self.active or self.settling:
            return
        start = self.i + 3
        stop = int(np.searchsorted(self.s, self.s[self.i] + sensor_range, side="right"))
        for k in range(start, min(stop, len(self.px))):
            x, y = float(self.px[k]), float(self.py[k])
            if costmap.is_lethal(x, y):
                if self.blocked_since is None:
                    self.blocked_since = now
                    self.blocked_reason = (f"path blocked {self.s[k] - self.s[self.i]:.1f} m ahead: "
                                           f"{costmap.blocker(x, y)}")
                    if self.replan_grace <= 0:
                        self.fail(self.blocked_reason, stuck=True)
                return
        self.blocked_since = None


class SpinMotion(Motion):
    kind = "spin"

    def __init__(self, yaw_now: float, angle: float, max_turn: float, now: float):
        self.target = yaw_now + angle
        self.max_turn = max_turn
        super().__init__(now, 5.0 + 2.0 * abs(angle) / max_turn)

    def command(self, x, y, yaw, speed, now):
        error = self.target - yaw
        if abs(error) < 0.02 and abs(self.yaw_rate) < 0.05:
            self.done = True
            return 0.0, 0.0
        w = max(-self.max_turn, min(self.max_turn, 3.0 * error))
        if abs(w) < 0.1 and abs(error) >= 0.02:
            w = math.copysign(0.1, error)
        return 0.0, w


class BackUpMotion(Motion):
    kind = "backup"

    def __init__(self, x: float, y: float, distance: float, speed: float, now: float):
        self.origin = (x, y)
        self.distance = distance
        self.speed = speed
        self.stopping = False
        super().__init__(now, 5.0 + 2.0 * distance / speed)

    def command(self, x, y, yaw, speed, now):
        travelled = math.hypot(x - self.origin[0], y - self.origin[1])
        if self.stopping or travelled >= self.distance - 0.01:
            self.stopping = True
            if speed < STOPPED_SPEED:
                self.done = True
            return 0.0, 0.0
        remaining = self.distance - travelled
        return -min(self.speed, max(0.05, 1.5 * remaining)), 0.0
