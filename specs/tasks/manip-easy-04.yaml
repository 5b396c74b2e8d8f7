id: manip-easy-04
domain: manipulation
level: easy
world: tabletop
palette: tabletop_manipulator
actions: [Pick, Place, MoveArmTo]
description: >
  Set the large red cube down on spot 2, then take the arm back to its home position.
initial:
  objects: [red_small, red_large, blue_medium, green_small]
goal:
  all:
    - on: {object: red_large, target: spot_2}
    - holding_nothing: true
    - arm_at: home
limits: {sim_seconds: 20, ticks: 400}
reference: reference/manip-easy-04.xml
