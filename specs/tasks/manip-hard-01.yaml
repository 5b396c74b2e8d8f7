id: manip-hard-01
domain: manipulation
level: hard
world: tabletop
palette: tabletop_manipulator
actions: [Pick, Place, IsHolding]
description: >
  Put the small red cube into the red bin. The gripper is worn: a grasp can slip, so try
  again when the cube is not lifted, up to three times.
initial:
  objects: [red_small, red_large, blue_medium, blue_large]
faults:
  - {kind: grasp_slip, object: red_small, attempt: 1}
goal:
  all:
    - in: {object: red_small, bin: bin_red}
    - holding_nothing: true
limits: {sim_seconds: 90, ticks: 3000}
reference: reference/manip-hard-01.xml
