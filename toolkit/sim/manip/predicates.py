"""Goal predicates of the manipulation domain, decided on the physical state.

Why these and not a general logic: each names one checkable arrangement of
cubes that a task description promises, and each reads the same facts the
skills read (:mod:`.scene`), so "the tree said SUCCESS" and "the goal holds"
are comparable.

===================  ===============================================  ============================================
predicate            args                                             holds when
===================  ===============================================  ============================================
``on``               ``{object, target}``                             the cube rests on ``target``: a cube
                                                                      (directly), a bin (anywhere inside), a zone
                                                                      or spot (standing on the table in it), or
                                                                      ``table``
``in``               ``{object, bin}``                                the cube lies inside the bin, not held
``stack``            ``[bottom, ..., top]``                           each cube rests directly on the previous one
                                                                      and the bottom one rests on something
``sorted_by``        ``{property: color|size, bins: {value: bin}}``   every present cube whose colour (size) is a
                                                                      key lies in that bin, and those bins hold no
                                                                      other cube
``holding_nothing``  anything (``true``)                              the gripper holds no cube
``holding``          ``object``                                       the gripper holds that cube
``arm_at``           a pose name                                      the tool point is within 1 cm of the pose
``missing``          ``object``                                       the cube is not in the scene (sanity checks)
===================  ===============================================  ============================================

Unknown predicates and bad arguments raise :class:`~toolkit.sim.base.SimError`.
"""

from __future__ import annotations

import math
from typing import Any

from ..base import SimError

PROPERTIES = ("color", "size")


def _object(sim, name: Any, predicate: str) -> str:
    if not isinstance(name, str) or name not in sim.world.objects:
        raise SimError(f"goal {predicate}: unknown object {name!r}; objects: {', '.join(sim.world.objects)}")
    return name


def _mapping(args: Any, keys: tuple[str, ...], predicate: str) -> dict:
    if not isinstance(args, dict):
        raise SimError(f"goal {predicate} takes a mapping with {', '.join(keys)}, got {args!r}")
    for key in args:
        if key not in keys:
            raise SimError(f"goal {predicate}: unknown argument {key!r} (it takes {', '.join(keys)})")
    for key in keys:
        if key not in args:
            raise SimError(f"goal {predicate}: missing argument {key!r}")
    return args


def _on(sim, args) -> bool:
    args = _mapping(args, ("object", "target"), "on")
    name = _object(sim, args["object"], "on")
    target = args["target"]
    if target != "table" and target not in sim.world.objects and target not in sim.world.places:
        raise SimError(f"goal on: unknown target {target!r} (a cube, bin, zone, spot or 'table')")
    return sim.scene.on(name, target)


def _in(sim, args) -> bool:
    args = _mapping(args, ("object", "bin"), "in")
    name = _object(sim, args["object"], "in")
    bin_name = args["bin"]
    if bin_name not in sim.world.bins():
        raise SimError(f"goal in: {bin_name!r} is not a bin ({', '.join(sim.world.bins())})")
    return sim.scene.exists(name) and sim.scene.bin_of(name) == bin_name and sim.scene.holding() != name


def _stack(sim, args) -> bool:
    if not isinstance(args, list) or len(args) < 2:
        raise SimError("goal stack takes a list of at least two cubes, bottom first")
    names = [_object(sim, n, "stack") for n in args]
    if len(set(names)) != len(names):
        raise SimError("goal stack: a cube appears twice")
    scene = sim.scene
    if not all(scene.exists(n) for n in names):
        return False
    if scene.support(names[0]) in (None, "floor"):
        return False
    return all(scene.support(upper) == lower for lower, upper in zip(names, names[1:]))


def _sorted_by(sim, args) -> bool:
    args = _mapping(args, ("property", "bins"), "sorted_by")
    prop = args["property"]
    if prop not in PROPERTIES:
        raise SimError(f"goal sorted_by: property must be one of {', '.join(PROPERTIES)}, got {prop!r}")
    bins = args["bins"]
    if not isinstance(bins, dict) or not bins:
        raise SimError("goal sorted_by: bins must map property values to bins")
    known = set(sim.world.colors if prop == "color" else sim.world.sizes)
    for value, bin_name in bins.items():
        if value not in known:
            raise SimError(f"goal sorted_by: {value!r} is not a {prop} of this world")
        if bin_name not in sim.world.bins():
            raise SimError(f"goal sorted_by: {bin_name!r} is not a bin")
    scene = sim.scene
    for name in scene.present:
        value = getattr(sim.world.objects[name], prop)
        where = None if scene.holding() == name else scene.bin_of(name)
        if value in bins:
            if where != bins[value]:
                return False
        elif where in bins.values():
            return False
    return True


def _holding_nothing(sim, args) -> bool:
    return sim.scene.holding() is None


def _holding(sim, args) -> bool:
    return sim.scene.holding() == _object(sim, args, "holding")


def _arm_at(sim, args) -> bool:
    if args not in sim.world.poses:
        raise SimError(f"goal arm_at: unknown pose {args!r} ({', '.join(sim.world.poses)})")
    return math.dist(sim.arm.position(), sim.world.poses[args]) <= 0.01


def _missing(sim, args) -> bool:
    return not sim.scene.exists(_object(sim, args, "missing"))


PREDICATES = {"on": _on, "in": _in, "stack": _stack, "sorted_by": _sorted_by, "holding_nothing": _holding_nothing,
              "holding": _holding, "arm_at": _arm_at, "missing": _missing}


def check(sim, predicate: str, args: Any) -> bool:
    function = PREDICATES.get(predicate)
    if function is None:
        raise SimError(f"goal predicate {predicate!r} is not known in the manipulation domain; known: "
                       f"{', '.join(PREDICATES)}")
    return bool(function(sim, args))
