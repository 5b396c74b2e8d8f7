id: manip-hard-03
domain: manipulation
level: hard
world: tabletop
palette: tabletop_manipulator
tags: [novel_primitive]
actions: [IsObjectVisible, Pick, Stack]
description: >
  Put the small yellow cube on top of the large blue cube, but only if the blue cube is
  actually on the table; if it isn't there, leave the yellow cube alone and don't move the
  arm. The camera sometimes misses a cube for a moment, so look for the blue cube up to
  three times before you decide it's gone.
initial:
  objects: [yellow_small, blue_large, red_large, green_medium]
variants:
  - name: blue_seen_at_once
    goal:
      all:
        - stack: [blue_large, yellow_small]
        - holding_nothing: true
  - name: camera_misses_twice
    faults:
      - {kind: sensor_false_negative, object: blue_large, sensor: visible, calls: 2}
    goal:
      all:
        - stack: [blue_large, yellow_small]
        - holding_nothing: true
  - name: blue_missing
    faults:
      - {kind: object_missing, object: blue_large}
    goal:
      all:
        - on: {object: yellow_small, target: spot_4}
        - holding_nothing: true
        - arm_at: home
goal:
  holding_nothing: true
structure:
  - retry_around: {condition: IsObjectVisible, object: blue_large}
  - condition_before: {condition: {condition: IsObjectVisible, object: blue_large}, action: {action: Pick, object: yellow_small}}
limits: {sim_seconds: 20, ticks: 400}
reference: reference/manip-hard-03.xml
