id: manip-medium-02
domain: manipulation
level: medium
world: tabletop
palette: tabletop_manipulator
actions: [DetectObject, Pick, Place]
description: >
  Sort the cubes by colour: every red cube goes into the red bin and every blue cube into
  the blue bin. There are two of each.
initial:
  objects: [red_small, red_large, blue_medium, blue_large]
goal:
  sorted_by: {property: color, bins: {red: bin_red, blue: bin_blue}}
limits: {sim_seconds: 120, ticks: 4000}
reference: reference/manip-medium-02.xml
