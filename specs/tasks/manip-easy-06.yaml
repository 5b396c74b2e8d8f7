id: manip-easy-06
domain: manipulation
level: easy
world: tabletop
palette: tabletop_manipulator
actions: [Pick, Stack]
description: >
  Put the small red cube on top of the large blue cube.
initial:
  objects: [red_small, blue_large, yellow_small, red_large]
goal:
  all:
    - stack: [blue_large, red_small]
    - holding_nothing: true
limits: {sim_seconds: 20, ticks: 400}
reference: reference/manip-easy-06.xml
