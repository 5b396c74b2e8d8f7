"""The manipulation domain: a tabletop gantry with a two-finger friction gripper.

Why a gantry and not an arm: three slide joints with position servos give an
exact, reachable-or-not workspace (a box) and need no inverse kinematics, so a
skill's failure is always about the task (out of reach, slipped, toppled) and
never about a solver. The gripper holds cubes by friction only: nothing is
welded, attached or teleported, so every success is physically earned.

Modules, one concern each:

* :mod:`.world`       the YAML world spec: loading, validation, bindings, MJCF;
* :mod:`.layout`      initial-state overrides and spawn-time faults -> object poses;
* :mod:`.faults`      fault kinds, their arguments and their seeded effects;
* :mod:`.controllers` gantry and gripper servo set-point generators;
* :mod:`.scene`       geometric facts read from physics (support, holding, bins);
* :mod:`.skills`      the palette's primitives as stateful skills;
* :mod:`.predicates`  goal predicates (``on``, ``in``, ``stack``, ``sorted_by`` ...);
* :mod:`.simulation`  :class:`TableSimulation`, tying the above to MuJoCo.
"""
