"""What every domain's world and simulation provide: the contract between physics and the rest.

A :class:`World` is a loaded ``specs/worlds/*.yaml`` file. It names the values
of the palette's world-bound port types (:meth:`World.bindings`, fed to
``Palette.bind`` so the validator rejects ``MoveTo location="kitchen"`` in a
world without a kitchen) and creates a :class:`Simulation` for an initial
state, a list of faults and a seed.

A :class:`Simulation` owns the MuJoCo model and data and the simulated clock
that the executor's timers also use. The episode loop alternates a tree tick
with :meth:`Simulation.step`, so skills only set targets and read state; they
never step physics themselves. Goals are checked through :meth:`check`, the
final state is reported by :meth:`state`.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from ..execute.clock import SimClock
from ..execute.skills import SkillRegistry


class SimError(Exception):
    """A world, initial state, fault or goal that cannot be simulated (a user mistake)."""


class Simulation:
    """Base class: subclasses set ``model``/``data`` and implement the hooks."""

    #: milliseconds of physics per MuJoCo step (the model's timestep)
    timestep_ms: float = 2.0

    def __init__(self, world: "World", seed: int = 0):
        self.world = world
        self.seed = seed
        self.clock = SimClock()
        self.model = None
        self.data = None

    # --- time --------------------------------------------------------------------
    def step(self, ms: float) -> None:
        """Advance physics by ``ms`` of simulated time, then let the clock's timers fire."""
        steps = max(1, int(round(ms / self.timestep_ms)))
        for _ in range(steps):
            self.control()
            self.physics_step()
        self.clock.advance(steps * self.timestep_ms)

    def physics_step(self) -> None:
        import mujoco

        mujoco.mj_step(self.model, self.data)

    def control(self) -> None:
        """Set actuator commands for the next physics step (controllers run here)."""

    # --- what the rest of the toolkit asks --------------------------------------------
    def skills(self) -> SkillRegistry:
        raise NotImplementedError

    def robot_position(self) -> tuple[float, ...] | None:
        return None

    def state(self) -> dict[str, Any]:
        """JSON-friendly physical state: robot, objects, doors, battery, gripper..."""
        raise NotImplementedError

    def check(self, predicate: str, args: Any) -> bool:
        """One goal predicate on the current state; raise :class:`SimError` if unknown."""
        raise SimError(f"goal predicate {predicate!r} is not known in the {self.world.domain} domain")

    def render(self, width: int = 640, height: int = 480, camera: str | None = None):
        """An RGB frame (numpy uint8 HxWx3) from an offscreen renderer."""
        import mujoco

        renderer = getattr(self, "_renderer", None)
        if renderer is None or renderer.width != width or renderer.height != height:
            renderer = mujoco.Renderer(self.model, height, width)
            self._renderer = renderer
        renderer.update_scene(self.data, camera=camera if camera is not None else -1)
        return renderer.render()


class World:
    """A loaded world spec; subclasses hold the domain's geometry."""

    domain = ""

    def __init__(self, name: str, source: str | None = None):
        self.name = name
        self.source = source

    def bindings(self) -> dict[str, list[str]]:
        """Values of the world-bound port types, e.g. ``{"location": [...], "door": [...]}``."""
        raise NotImplementedError

    def mjcf(self, initial: Mapping[str, Any] | None = None) -> str:
        """The MJCF XML of the scene in the given initial state."""
        raise NotImplementedError

    def simulation(self, initial: Mapping[str, Any] | None = None, faults: Sequence[Mapping[str, Any]] = (),
                   seed: int = 0) -> Simulation:
        raise NotImplementedError
