id: nav-hard-04
domain: navigation
level: hard
world: warehouse
palette: mobile_base
tags: [novel_primitive]
actions: [MoveTo, DetectObject, RoundRobin]
description: >
  Box 1 has gone astray somewhere on the west side. Patrol shelf A, the west aisle and shelf B in turn, looking for
  it at every stop, and keep going round (the camera sometimes misses it, so one lap may not be enough) until you
  spot it, at most six stops in all. Stop as soon as you see it and tell me where it was.
structure:
  - uses: {action: RoundRobin}
  - loop: {action: DetectObject, object: box_1}
variants:
  - name: on_shelf_b
    faults: []
    goal:
      object_found: {object: box_1, location: shelf_b}
    limits: {sim_seconds: 25}
  - name: on_shelf_a_missed_once
    faults:
      - {kind: object_displaced, object: box_1, to: shelf_a}
      - {kind: sensor_false_negative, count: 1, sensor: DetectObject}
    goal:
      object_found: {object: box_1, location: shelf_a}
    limits: {sim_seconds: 41}
  - name: in_the_aisle
    faults: [{kind: object_displaced, object: box_1, to: aisle_west}]
    goal:
      object_found: {object: box_1, location: aisle_west}
    limits: {sim_seconds: 16}
goal:
  object_found: box_1
limits: {sim_seconds: 41, ticks: 900}
reference: reference/nav-hard-04.xml
