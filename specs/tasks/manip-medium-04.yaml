id: manip-medium-04
domain: manipulation
level: medium
world: tabletop
palette: tabletop_manipulator
actions: [Pick, Place, Stack, MoveArmTo]
description: >
  Build a three-cube tower in zone B: the large yellow cube at the bottom, the medium green
  cube in the middle and the small red cube on top. Send the arm home when the tower is done.
initial:
  objects: [red_small, green_medium, yellow_large, blue_medium]
goal:
  all:
    - stack: [yellow_large, green_medium, red_small]
    - on: {object: yellow_large, target: zone_b}
    - holding_nothing: true
    - arm_at: home
structure:
  - order: [{action: Place, object: yellow_large}, {action: Stack, object: green_medium}, {action: Stack, object: red_small}]
limits: {sim_seconds: 40, ticks: 800}
reference: reference/manip-medium-04.xml
