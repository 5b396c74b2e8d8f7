"""Geometric facts read from the physics state: where cubes are, what rests on what, what is held.

Why geometry plus contacts rather than bookkeeping: skills must judge their
own physical outcome (did the cube come up with the fingers? did the stack
stay up?), and goals are checked on the final state. Both read the same
facts from MuJoCo's poses and contact list, so a skill can never believe it
succeeded where the goal checker sees otherwise.

* *held*: a cube touched by both finger pads;
* *support*: the cube under its bottom face (its top within 6 mm, the centre
  over its footprint), else the bin it lies in, else ``table`` (bottom on the
  table top), ``floor`` (fell off), or None (in the air, tilted on an edge);
* *in a bin*: centre inside the bin's walls, below its rim;
* *on a zone / spot*: resting on the table with the centre inside it.

Facts are cached per physics time, so a tick's many queries cost one pass.
"""

from __future__ import annotations

import math

from .world import BIN_FLOOR, TableWorld

#: how far a bottom face may sit from the surface below it and still rest on it (m)
REST_TOLERANCE = 0.006


class Scene:
    def __init__(self, world: TableWorld, model, data, present: list[str]):
        import mujoco

        self.world, self.model, self.data = world, model, data
        self.table_z = world.table.height
        self.present = list(present)
        self.body = {n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in self.present}
        self.geom = {n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n) for n in self.present}
        self.owner = {g: n for n, g in self.geom.items()}
        self.pads = (mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "pad_l"),
                     mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "pad_r"))
        self.half = {n: world.objects[n].half for n in self.present}
        self._time = None
        self._facts: dict = {}

    # --- cached snapshot ------------------------------------------------------------------
    def _snapshot(self) -> dict:
        t = float(self.data.time)
        if t != self._time or not self._facts:
            self._time = t
            self._facts = self._compute()
        return self._facts

    def invalidate(self) -> None:
        self._time = None

    def _compute(self) -> dict:
        data = self.data
        pos, ext = {}, {}
        for name, body in self.body.items():
            p = data.xpos[body]
            pos[name] = (float(p[0]), float(p[1]), float(p[2]) - self.table_z)
            m = data.xmat[body]
            h = self.half[name]
            ext[name] = (h * (abs(m[0]) + abs(m[1]) + abs(m[2])), h * (abs(m[3]) + abs(m[4]) + abs(m[5])),
                         h * (abs(m[6]) + abs(m[7]) + abs(m[8])))
        touching: dict[str, set[int]] = {}
        pad_l, pad_r = self.pads
        ncon = data.ncon
        if ncon:
            g1 = data.contact.geom1[:ncon].tolist()
            g2 = data.contact.geom2[:ncon].tolist()
            for a, b in zip(g1, g2):
                if a in (pad_l, pad_r) and b in self.owner:
                    touching.setdefault(self.owner[b], set()).add(a)
                elif b in (pad_l, pad_r) and a in self.owner:
                    touching.setdefault(self.owner[a], set()).add(b)
        held = [n for n in self.present if len(touching.get(n, ())) == 2]
        holding = held[0] if held else None
        support: dict[str, str | None] = {}
        in_bin: dict[str, str | None] = {}
        for name in self.present:
            in_bin[name] = self._bin_of(pos[name], ext[name])
            support[name] = None if name == holding else self._support(name, pos, ext, in_bin[name])
        return {"pos": pos, "ext": ext, "holding": holding, "touching": touching, "support": support,
                "in_bin": in_bin}

    def _bin_of(self, p, e) -> str | None:
        for name in self.world.bins():
            b = self.world.places[name]
            if abs(p[0] - b.x) <= b.half[0] + 0.002 and abs(p[1] - b.y) <= b.half[1] + 0.002 \
                    and -0.01 < p[2] - e[2] < BIN_FLOOR + b.height:
                return name
        return None

    def _support(self, name, pos, ext, bin_name) -> str | None:
        x, y, z = pos[name]
        bottom = z - ext[name][2]
        for other in self.present:
            if other == name:
                continue
            ox, oy, oz = pos[other]
            oe = ext[other]
            if abs(bottom - (oz + oe[2])) <= REST_TOLERANCE and abs(x - ox) <= oe[0] and abs(y - oy) <= oe[1]:
                return other
        if bin_name is not None:
            return bin_name
        hx, hy = self.world.table.half
        if abs(bottom) <= REST_TOLERANCE and abs(x) <= hx and abs(y) <= hy:
            return "table"
        if bottom + self.table_z <= REST_TOLERANCE:
            return "floor"
        return None

    # --- queries --------------------------------------------------------------------------
    def exists(self, name: str) -> bool:
        return name in self.body

    def position(self, name: str) -> tuple[float, float, float]:
        return self._snapshot()["pos"][name]

    def extents(self, name: str) -> tuple[float, float, float]:
        return self._snapshot()["ext"][name]

    def top(self, name: str) -> float:
        return self.position(name)[2] + self.extents(name)[2]

    def holding(self) -> str | None:
        return self._snapshot()["holding"]

    def touching_pads(self, name: str) -> int:
        return len(self._snapshot()["touching"].get(name, ()))

    def support(self, name: str) -> str | None:
        return self._snapshot()["support"].get(name)

    def bin_of(self, name: str) -> str | None:
        return self._snapshot()["in_bin"].get(name)

    def covered_by(self, name: str) -> list[str]:
        """Cubes resting directly on ``name``."""
        support = self._snapshot()["support"]
        return [n for n in self.present if support.get(n) == name]

    def places_of(self, name: str) -> list[str]:
        """Zones and spots ``name`` stands in, directly on the table."""
        if self.support(name) != "table":
            return []
        x, y, _ = self.position(name)
        return [p.name for p in self.world.places.values() if p.kind != "bin" and p.contains(x, y)]

    def on(self, name: str, target: str) -> bool:
        """``name`` rests on ``target``: a cube (directly), a bin (anywhere inside), a zone or spot, the table."""
        if name not in self.body:
            return False
        if target in self.world.objects:
            return self.support(name) == target
        if target == "table":
            return self.support(name) == "table"
        place = self.world.places.get(target)
        if place is None:
            return False
        if place.kind == "bin":
            return self.bin_of(name) == target and name != self.holding()
        return target in self.places_of(name)

    def bin_contents(self, bin_name: str) -> list[str]:
        holding = self.holding()
        return [n for n in self.present if self.bin_of(n) == bin_name and n != holding]

    def visible(self, name: str) -> bool:
        """Seen from the overhead camera: on the table, in a bin or on a stack, not held, not covered."""
        if name not in self.body or name == self.holding():
            return False
        if self.support(name) in (None, "floor"):
            return False
        return not self.covered_by(name)

    def stack_above(self, name: str) -> list[str]:
        """The cubes resting (directly or through others) on ``name``, bottom first."""
        out, current = [], name
        while True:
            above = self.covered_by(current)
            if not above:
                return out
            current = above[0]
            out.append(current)

    def stacks(self) -> list[list[str]]:
        """Every stack of two or more cubes, bottom first."""
        support = self._snapshot()["support"]
        out = []
        for name in self.present:
            if support.get(name) not in self.body and support.get(name) is not None and self.covered_by(name):
                out.append([name] + self.stack_above(name))
        return out

    def speed(self, name: str) -> float:
        """Linear speed of a cube (m/s), from its free joint's velocity."""
        body = self.body[name]
        joint = self.model.body_jntadr[body]
        dof = self.model.jnt_dofadr[joint]
        v = self.data.qvel[dof:dof + 3]
        return math.sqrt(float(v[0]) ** 2 + float(v[1]) ** 2 + float(v[2]) ** 2)
