"""The navigation domain: a wheeled base on a mapped floor, in MuJoCo.

``world`` loads ``specs/worlds/*.yaml`` with ``domain: navigation`` and
compiles it to MJCF (``templates/world.xml.j2``); ``scenario`` folds a task's
initial state and faults into one start state; ``simulation`` runs the base
(with ``costmap``, ``planner``, ``motion`` and ``battery``); ``skills``
implements the ``mobile_base`` palette over it; ``predicates`` decides goals.
Nothing here imports MuJoCo until a simulation is created.
"""
