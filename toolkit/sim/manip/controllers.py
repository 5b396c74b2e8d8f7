"""Servo set-point generators for the gantry and the gripper, run once per physics step.

Why set-points and not torques: MuJoCo's position actuators are the servos;
what they need is a target that moves smoothly. Jumping a target across the
table would fling a held cube off the fingers, so the gantry's set-point
follows a trapezoidal velocity profile (speed and acceleration from the
world spec) along a straight line; the fingers ramp at a fixed speed and
squeeze with a force cap, so a closed gripper holds a cube at ``grip_force``
per finger whatever its size.

Skills only call :meth:`move_to`, :meth:`open`, :meth:`close`, :meth:`stop`
and read :meth:`reached` / :meth:`settled`; :meth:`update` is called by the
simulation's ``control()`` before every ``mj_step``.
"""

from __future__ import annotations

import math

from .scene_xml import FINGER_SQUEEZE
from .world import FINGER_GAP, FINGER_TRAVEL

#: a move is done when the tool is this close to its target (m) and this slow (m/s)
REACH_TOLERANCE = 0.002
REACH_SPEED = 0.01
FINGER_SPEED = 0.15        # m/s per finger
FINGER_SETTLE_SPEED = 0.004


class GantryController:
    """Straight-line moves of the tool point with limited speed and acceleration."""

    def __init__(self, model, data, speed: float, acceleration: float):
        import mujoco

        self.data = data
        self.joint_qpos = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, a)] for a in "xyz"]
        self.joint_dof = [model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, a)] for a in "xyz"]
        self.actuators = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in "xyz"]
        self.speed = speed
        self.acceleration = acceleration
        self.setpoint = self.position()
        self.target = list(self.setpoint)
        self.velocity = [0.0, 0.0, 0.0]

    def reset_to(self, xyz) -> None:
        """Place the servo set-point at ``xyz`` (used once, at the start)."""
        self.setpoint = list(xyz)
        self.target = list(xyz)
        self.velocity = [0.0, 0.0, 0.0]
        self._write()

    # --- commands ---------------------------------------------------------------------
    def move_to(self, xyz) -> None:
        self.target = [float(v) for v in xyz]

    def stop(self) -> None:
        """Brake to a halt where the set-point can stop within the acceleration limit."""
        v = math.sqrt(sum(c * c for c in self.velocity))
        if v < 1e-9:
            self.target = list(self.setpoint)
            return
        brake = v * v / (2 * self.acceleration)
        self.target = [s + c / v * brake for s, c in zip(self.setpoint, self.velocity)]

    # --- state ------------------------------------------------------------------------
    def position(self) -> list[float]:
        qpos = self.data.qpos
        return [float(qpos[i]) for i in self.joint_qpos]

    def speed_now(self) -> float:
        qvel = self.data.qvel
        return math.sqrt(sum(float(qvel[i]) ** 2 for i in self.joint_dof))

    def moving(self) -> bool:
        return self.setpoint != self.target

    def reached(self, tolerance: float = REACH_TOLERANCE) -> bool:
        if self.moving():
            return False
        here = self.position()
        error = math.sqrt(sum((h - t) ** 2 for h, t in zip(here, self.target)))
        return error <= tolerance and self.speed_now() <= REACH_SPEED

    # --- per physics step -------------------------------------------------------------
    def update(self, dt: float) -> None:
        if self.setpoint != self.target or any(self.velocity):
            d = [t - s for t, s in zip(self.target, self.setpoint)]
            dist = math.sqrt(sum(c * c for c in d))
            v = self.velocity
            if dist < 1e-7:
                self.setpoint = list(self.target)
                self.velocity = [0.0, 0.0, 0.0]
            else:
                want = min(self.speed, math.sqrt(2 * self.acceleration * dist))
                desired = [c / dist * want for c in d]
                change = [w - c for w, c in zip(desired, v)]
                size = math.sqrt(sum(c * c for c in change))
                limit = self.acceleration * dt
                if size > limit:
                    change = [c * limit / size for c in change]
                v = [c + ch for c, ch in zip(v, change)]
                step = [c * dt for c in v]
                if math.sqrt(sum(c * c for c in step)) >= dist:
                    self.setpoint = list(self.target)
                    v = [0.0, 0.0, 0.0]
                else:
                    self.setpoint = [s + c for s, c in zip(self.setpoint, step)]
                self.velocity = v
        self._write()

    def _write(self) -> None:
        ctrl = self.data.ctrl
        for a, s in zip(self.actuators, self.setpoint):
            ctrl[a] = s


class GripperController:
    """Two fingers driven together; ``close`` squeezes at the actuators' force limit."""

    OPEN = FINGER_TRAVEL
    CLOSED = -FINGER_SQUEEZE

    def __init__(self, model, data):
        import mujoco

        self.data = data
        joints = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in ("finger_l", "finger_r")]
        self.qpos = [model.jnt_qposadr[j] for j in joints]
        self.dof = [model.jnt_dofadr[j] for j in joints]
        self.actuators = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in ("finger_l", "finger_r")]
        self.setpoint = self.finger()
        self.target = self.setpoint
        self.closing = False

    def reset_to(self, finger: float) -> None:
        self.setpoint = self.target = finger
        self._write()

    # --- commands ---------------------------------------------------------------------
    def open(self, width: float | None = None) -> None:
        """Open to ``width`` between the pads (fully when None)."""
        finger = self.OPEN if width is None else min(self.OPEN, max(0.0, width / 2 - FINGER_GAP))
        self.target = finger
        self.closing = False

    def close(self) -> None:
        self.target = self.CLOSED
        self.closing = True

    def stop(self) -> None:
        """Hold the fingers where their set-point is now."""
        self.target = self.setpoint

    # --- state ------------------------------------------------------------------------
    def finger(self) -> float:
        qpos = self.data.qpos
        return (float(qpos[self.qpos[0]]) + float(qpos[self.qpos[1]])) / 2

    def opening(self) -> float:
        """Distance between the pads (m)."""
        return 2 * (FINGER_GAP + self.finger())

    def settled(self) -> bool:
        if self.setpoint != self.target:
            return False
        qvel = self.data.qvel
        return all(abs(float(qvel[d])) <= FINGER_SETTLE_SPEED for d in self.dof)

    # --- per physics step -------------------------------------------------------------
    def update(self, dt: float) -> None:
        if self.setpoint != self.target:
            step = FINGER_SPEED * dt
            if abs(self.target - self.setpoint) <= step:
                self.setpoint = self.target
            else:
                self.setpoint += step if self.target > self.setpoint else -step
        self._write()

    def _write(self) -> None:
        ctrl = self.data.ctrl
        for a in self.actuators:
            ctrl[a] = self.setpoint
