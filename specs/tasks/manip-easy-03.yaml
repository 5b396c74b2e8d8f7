id: manip-easy-03
domain: manipulation
level: easy
world: tabletop
palette: tabletop_manipulator
actions: [Pick, Place]
description: >
  Move the small yellow cube over to zone A.
initial:
  objects: [red_small, green_medium, yellow_small, red_large]
goal:
  all:
    - on: {object: yellow_small, target: zone_a}
    - holding_nothing: true
limits: {sim_seconds: 20, ticks: 400}
reference: reference/manip-easy-03.xml
