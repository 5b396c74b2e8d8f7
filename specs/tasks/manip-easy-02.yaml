id: manip-easy-02
domain: manipulation
level: easy
world: tabletop
palette: tabletop_manipulator
tags: [novel_primitive]
actions: [Pick, MoveArmTo, OpenGripper]
description: >
  Drop the large blue cube into the blue bin. No need to lower it in: carry it over the bin
  and just let go.
initial:
  objects: [red_small, blue_large, yellow_small, blue_medium]
goal:
  all:
    - in: {object: blue_large, bin: bin_blue}
    - holding_nothing: true
limits: {sim_seconds: 20, ticks: 400}
reference: reference/manip-easy-02.xml
