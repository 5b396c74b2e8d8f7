id: manip-medium-01
domain: manipulation
level: medium
world: tabletop
palette: tabletop_manipulator
actions: [Pick, Stack, MoveArmTo]
description: >
  Build a tower: the large red cube at the bottom, the medium green cube on it and the
  small yellow cube on top, then bring the arm back home.
initial:
  objects: [red_large, green_medium, blue_medium, yellow_small]
goal:
  all:
    - stack: [red_large, green_medium, yellow_small]
    - holding_nothing: true
    - arm_at: home
limits: {sim_seconds: 90, ticks: 3000}
reference: reference/manip-medium-01.xml
