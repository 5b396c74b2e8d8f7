id: manip-easy-05
domain: manipulation
level: easy
world: tabletop
palette: tabletop_manipulator
actions: [Pick, MoveArmTo]
description: >
  Pick up the small green cube and hold it for me at the ready position. Don't let go of it.
initial:
  objects: [green_small, green_medium, blue_large, yellow_large]
goal:
  all:
    - holding: green_small
    - arm_at: ready
limits: {sim_seconds: 20, ticks: 400}
reference: reference/manip-easy-05.xml
