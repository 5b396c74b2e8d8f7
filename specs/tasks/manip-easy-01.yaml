id: manip-easy-01
domain: manipulation
level: easy
world: tabletop
palette: tabletop_manipulator
actions: [Pick, Place]
description: >
  Put the small red cube into the red bin.
initial:
  objects: [red_small, red_large, blue_medium, blue_large]
goal:
  all:
    - in: {object: red_small, bin: bin_red}
    - holding_nothing: true
limits: {sim_seconds: 60, ticks: 2000}
reference: reference/manip-easy-01.xml
