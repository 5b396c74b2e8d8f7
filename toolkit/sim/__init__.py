"""Simulation: MuJoCo worlds compiled from YAML, robot skills over physics, goals and faults.

A world (``specs/worlds/*.yaml``) is data; its ``domain`` (navigation or
manipulation) picks the small physics binding that compiles it to MJCF and
implements the palette's primitives as skills. A task picks a world, overrides
its initial state, declares faults and a goal; :mod:`.episode` ticks a tree
against it and reports the result.
"""
