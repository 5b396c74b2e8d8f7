"""``TableSimulation``: the tabletop world in MuJoCo, with the robot API its skills use.

Why the robot API lives here and not in the skills: grasp counting (which the
``grasp_slip`` fault keys on), friction changes, sensor faults and bin/zone
bookkeeping must be shared by every skill instance of a tree, and the goal
checker must see exactly what the skills saw. Physics only advances in
:meth:`Simulation.step` (the episode loop); skills set targets and read state.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

from ..base import Simulation
from .controllers import GantryController, GripperController
from .faults import SLIP_FRICTION, parse_faults, apply_displacements
from .layout import bin_slots, footprints_clear, resolve_layout, zone_candidates
from .scene import Scene
from .world import TableWorld

#: physics run before the first tick so the cubes rest on their supports
SETTLE_STEPS = 100


class TableSimulation(Simulation):
    def __init__(self, world: TableWorld, initial: Mapping[str, Any] | None = None,
                 faults: Sequence[Mapping[str, Any]] = (), seed: int = 0):
        import mujoco

        super().__init__(world, seed)
        self.world: TableWorld = world
        self.faults = parse_faults(world, faults)
        layout = resolve_layout(world, initial, missing=self.faults.missing)
        apply_displacements(world, layout, self.faults, seed)
        self.layout = layout
        self.xml = world.render_mjcf(layout)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        self.timestep_ms = float(self.model.opt.timestep) * 1000.0
        self._dt = float(self.model.opt.timestep)
        self.scene = Scene(world, self.model, self.data, layout.present())
        self.arm = GantryController(self.model, self.data, world.gantry.speed, world.gantry.acceleration)
        self.gripper = GripperController(self.model, self.data)
        for value, joint in zip(layout.arm, self.arm.joint_qpos):
            self.data.qpos[joint] = value
        for joint in self.gripper.qpos:
            self.data.qpos[joint] = GripperController.OPEN
        self.arm.reset_to(layout.arm)
        self.gripper.reset_to(GripperController.OPEN)
        mujoco.mj_forward(self.model, self.data)
        #: grasps made so far, per cube (what grasp_slip counts)
        self.grasps: dict[str, int] = {name: 0 for name in layout.present()}
        self._slipping: str | None = None
        self._friction = {name: tuple(float(v) for v in self.model.geom_friction[g])
                          for name, g in self.scene.geom.items()}
        #: what the skills did and why they failed, in order (JSON-friendly)
        self.events: list[dict] = []
        for _ in range(SETTLE_STEPS):
            self.control()
            mujoco.mj_step(self.model, self.data)
        self.data.time = 0.0
        self.scene.invalidate()

    # --- the episode loop's hooks -----------------------------------------------------------
    def control(self) -> None:
        self.arm.update(self._dt)
        self.gripper.update(self._dt)

    def skills(self):
        from .skills import build_registry

        return build_registry(self)

    def robot_position(self) -> tuple[float, ...]:
        return tuple(self.arm.position())

    def render(self, width: int = 640, height: int = 480, camera: str | None = None):
        """A frame from the ``overview`` camera unless another (``top``, or -1 for free) is named."""
        return super().render(width, height, "overview" if camera is None else camera)

    def check(self, predicate: str, args: Any) -> bool:
        from .predicates import check

        return check(self, predicate, args)

    def state(self) -> dict[str, Any]:
        scene, world = self.scene, self.world

        def r(v: float) -> float:
            return round(float(v), 5)

        objects = {}
        for name in scene.present:
            obj = world.objects[name]
            x, y, z = scene.position(name)
            quat = self.data.xquat[scene.body[name]]
            objects[name] = {"color": obj.color, "size": obj.size, "position": [r(x), r(y), r(z)],
                             "quat": [r(q) for q in quat], "on": scene.support(name), "in": scene.bin_of(name),
                             "places": scene.places_of(name), "visible": scene.visible(name)}
        holding = scene.holding()
        return {
            "time_s": round(self.clock.now_s(), 6),
            "gripper": {"position": [r(v) for v in self.arm.position()], "opening": r(self.gripper.opening()),
                        "holding": holding, "empty": holding is None},
            "objects": objects,
            "missing": list(self.layout.absent),
            "bins": {b: scene.bin_contents(b) for b in world.bins()},
            "zones": {z: [n for n in scene.present if z in scene.places_of(n)] for z in world.zones()},
            "stacks": scene.stacks(),
            "grasps": dict(self.grasps),
        }

    # --- robot API used by the skills ------------------------------------------------------------
    def reachable(self, xyz) -> bool:
        return self.world.gantry.reachable(*xyz, slack=1e-6)

    def open_gripper(self, width: float | None = None) -> None:
        self._restore_friction()
        self.gripper.open(width)

    def close_gripper(self) -> None:
        self.gripper.close()

    def register_grasp(self) -> str | None:
        """Count a grasp of the cube now between the pads; a faulted attempt loses its friction."""
        self._restore_friction()          # a slip lasts one grasp, even without an opening between
        held = self.scene.holding()
        if held is None:
            return None
        self.grasps[held] = self.grasps.get(held, 0) + 1
        if self.grasps[held] in self.faults.slips.get(held, ()):
            self.model.geom_friction[self.scene.geom[held]] = SLIP_FRICTION
            self._slipping = held
            self.note("fault", f"grasp_slip: grasp {self.grasps[held]} of {held} slips")
        return held

    def _restore_friction(self) -> None:
        if self._slipping is not None:
            self.model.geom_friction[self.scene.geom[self._slipping]] = self._friction[self._slipping]
            self._slipping = None

    def sense_visible(self, name: str) -> bool:
        """IsObjectVisible's reading, after sensor faults."""
        seen = self.scene.visible(name)
        if seen:
            for fault in self.faults.false_negatives:
                if fault.applies("visible", name):
                    fault.remaining -= 1
                    self.note("fault", f"sensor_false_negative: {name} not seen")
                    return False
        return seen

    def detect(self, color: str, size: str) -> str | None:
        """DetectObject's reading: the first matching cube lying free (not in a bin), after sensor faults."""
        found = []
        for name in self.scene.present:
            obj = self.world.objects[name]
            if color not in ("any", obj.color) or size not in ("any", obj.size):
                continue
            if self.scene.visible(name) and self.scene.bin_of(name) is None:
                found.append(name)
        for fault in self.faults.false_negatives:
            if fault.remaining <= 0 or "detect" not in fault.sensors:
                continue
            if fault.object is None:
                if found:
                    fault.remaining -= 1
                    self.note("fault", "sensor_false_negative: detection missed every cube")
                    return None
            elif fault.object in found:
                fault.remaining -= 1
                found.remove(fault.object)
                self.note("fault", f"sensor_false_negative: detection missed {fault.object}")
        return found[0] if found else None

    def bin_drop_point(self, bin_name: str, half: float) -> tuple[float, float] | None:
        """The free slot of a bin farthest from the cubes already in it (None when full)."""
        place = self.world.places[bin_name]
        contents = self.scene.bin_contents(bin_name)
        if len(contents) >= place.capacity:
            return None
        inside = [self.scene.position(n)[:2] for n in contents]
        best, best_gap = None, -1.0
        for sx, sy in bin_slots(place):
            gap = min((max(abs(sx - x), abs(sy - y)) for x, y in inside), default=math.inf)
            if gap > best_gap + 1e-9:
                best, best_gap = (sx, sy), gap
        return best

    def table_footprints(self, exclude: set[str]) -> list[tuple[float, float, float]]:
        out = []
        for name in self.scene.present:
            if name in exclude or self.scene.bin_of(name) is not None:
                continue
            x, y, z = self.scene.position(name)
            if z < 0.3:
                out.append((x, y, max(self.scene.extents(name)[:2])))
        return out

    def zone_point(self, zone: str, name: str) -> tuple[float, float] | None:
        """A free point of a zone where cube ``name`` fits and the gantry reaches, or None."""
        half = self.world.objects[name].half
        others = self.table_footprints({name})
        for x, y in zone_candidates(self.world.places[zone], half):
            if footprints_clear(x, y, half, others) and self.reachable((x, y, self.world.gantry.travel_height)):
                return (x, y)
        return None

    def spot_blocker(self, spot: str, name: str) -> str | None:
        """The cube standing where ``name`` would go at ``spot``, if any."""
        place = self.world.places[spot]
        half = self.world.objects[name].half
        for other in self.scene.present:
            if other == name or self.scene.bin_of(other) is not None:
                continue
            x, y, z = self.scene.position(other)
            if z < 0.3 and not footprints_clear(place.x, place.y, half, [(x, y, max(self.scene.extents(other)[:2]))],
                                                margin=0.003):
                return other
        return None

    def note(self, kind: str, message: str, node=None) -> None:
        event = {"time_ms": round(self.clock.now_ms(), 3), "kind": kind, "message": message}
        if node is not None:
            event["node"] = node.path
        self.events.append(event)
