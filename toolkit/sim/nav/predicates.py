"""Goal predicates of the navigation domain, decided on the simulation's final physical state.

A task's goal combines these leaves with ``all`` / ``any`` / ``not``
(:mod:`toolkit.sim.goals`). Arguments are checked; a wrong one raises
:class:`~toolkit.sim.base.SimError` naming the predicate.

======================  =====================================================  =====================================
predicate               arguments                                              holds when
======================  =====================================================  =====================================
``at``                  ``LOCATION`` (or ``{location: LOCATION}``)             the robot is within the world's
                                                                               tolerance of it now
``visited``             ``[A, B, ...]`` (in this order) or                     the robot stopped at each (speed
                        ``{locations: [A, B], ordered: false}``                < 0.1 m/s within tolerance); ordered:
                                                                               as a subsequence of the visit log
``battery_above``       ``LEVEL`` 0..1 (or ``{level: LEVEL}``)                 the charge is above it now
``at_dock``             ``true`` (or ``false`` for "not at the dock")          the robot is at the dock now
``returned_to_dock``    ``true``                                               it went more than 1 m from the dock
                                                                               and is back there now
``object_found``        ``OBJECT`` (or ``{object: OBJECT, location: LOC}``)     DetectObject or IsObjectAt saw it
                                                                               (at LOC, when given)
``door_open``           ``DOOR``                                               the door is open now
``no_collision``        ``true``                                               no motion ended in a collision
======================  =====================================================  =====================================
"""

from __future__ import annotations

from typing import Any, Callable

from ..base import SimError

PREDICATES: dict[str, Callable[[Any, Any], bool]] = {}


def predicate(name: str):
    def register(function):
        PREDICATES[name] = function
        return function

    return register


def check(sim, name: str, args: Any) -> bool:
    function = PREDICATES.get(name)
    if function is None:
        import difflib

        close = difflib.get_close_matches(str(name), list(PREDICATES), n=1)
        raise SimError(f"goal predicate {name!r} is not known in the navigation domain"
                       + (f"; did you mean {close[0]!r}?" if close else f" (known: {', '.join(PREDICATES)})"))
    return bool(function(sim, args))


def _name(sim, args: Any, key: str, kind: str, names, predicate_name: str) -> str:
    if isinstance(args, dict):
        unknown = [k for k in args if k != key]
        if unknown or key not in args:
            raise SimError(f"goal {predicate_name}: expected {{{key}: NAME}}, got {args!r}")
        args = args[key]
    if not isinstance(args, str) or args not in names:
        raise SimError(f"goal {predicate_name}: {args!r} is not a {kind} of {sim.world.name} "
                       f"({kind}s: {', '.join(names)})")
    return args


def _flag(args: Any, predicate_name: str) -> bool:
    if args is None:
        return True
    if not isinstance(args, bool):
        raise SimError(f"goal {predicate_name}: expected true or false, got {args!r}")
    return args


@predicate("at")
def at(sim, args) -> bool:
    name = _name(sim, args, "location", "location", list(sim.world.locations), "at")
    return sim.distance_to(name) <= sim.world.tolerance


@predicate("visited")
def visited(sim, args) -> bool:
    ordered = True
    if isinstance(args, dict):
        unknown = [k for k in args if k not in ("locations", "ordered")]
        if unknown or "locations" not in args:
            raise SimError(f"goal visited: expected {{locations: [...], ordered: true|false}}, got {args!r}")
        ordered = args.get("ordered", True)
        if not isinstance(ordered, bool):
            raise SimError("goal visited: ordered must be true or false")
        args = args["locations"]
    if isinstance(args, str):
        args = [args]
    if not isinstance(args, list) or not args:
        raise SimError(f"goal visited: expected a list of locations, got {args!r}")
    for name in args:
        _name(sim, name, "location", "location", list(sim.world.locations), "visited")
    log = sim.visited
    if not ordered:
        return all(name in log for name in args)
    position = 0
    for name in args:
        try:
            position = log.index(name, position) + 1
        except ValueError:
            return False
    return True


@predicate("battery_above")
def battery_above(sim, args) -> bool:
    if isinstance(args, dict):
        if set(args) != {"level"}:
            raise SimError(f"goal battery_above: expected {{level: 0..1}}, got {args!r}")
        args = args["level"]
    if isinstance(args, bool) or not isinstance(args, (int, float)) or not 0 <= args <= 1:
        raise SimError(f"goal battery_above: expected a charge fraction 0..1, got {args!r}")
    return sim.battery.level > args


@predicate("at_dock")
def at_dock(sim, args) -> bool:
    return sim.docked() == _flag(args, "at_dock")


@predicate("returned_to_dock")
def returned_to_dock(sim, args) -> bool:
    return (sim.left_dock and sim.docked()) == _flag(args, "returned_to_dock")


@predicate("object_found")
def object_found(sim, args) -> bool:
    where = None
    if isinstance(args, dict):
        unknown = [k for k in args if k not in ("object", "location")]
        if unknown or "object" not in args:
            raise SimError(f"goal object_found: expected OBJECT or {{object: OBJECT, location: LOC}}, got {args!r}")
        if "location" in args:
            where = _name(sim, args["location"], "location", "location", list(sim.world.locations),
                          "object_found")
        args = args["object"]
    name = _name(sim, args, "object", "object", list(sim.world.boxes), "object_found")
    if name not in sim.found:
        return False
    return where is None or sim.found[name] == where


@predicate("door_open")
def door_open(sim, args) -> bool:
    name = _name(sim, args, "door", "door", list(sim.world.doors), "door_open")
    return sim.door_open[name]


@predicate("no_collision")
def no_collision(sim, args) -> bool:
    return (sim.collisions == 0) == _flag(args, "no_collision")
