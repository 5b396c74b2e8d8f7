id: nav-hard-06
domain: navigation
level: hard
world: warehouse
palette: mobile_base
actions: [MoveTo, DetectObject]
description: >
  Find box 2, then come back to the packing station to report where it is. Look on shelf C first and on shelf D
  if it isn't there. The camera misses things now and then, so at each shelf look up to three times before you
  decide the box isn't there.
initial:
  robot: door_a_east
structure:
  - retry_around: {action: DetectObject, object: box_2}
  - fallback_guards: {action: DetectObject, object: box_2}
  - order: [{action: MoveTo, location: shelf_c}, {action: MoveTo, location: shelf_d}, {action: MoveTo, location: packing}]
variants:
  - name: shelf_c_missed_twice
    faults: [{kind: sensor_false_negative, count: 2, sensor: DetectObject}]
    goal:
      all:
        - object_found: {object: box_2, location: shelf_c}
        - at: packing
    limits: {sim_seconds: 16}
  - name: shelf_d_missed_twice
    faults:
      - {kind: object_displaced, object: box_2, to: shelf_d}
      - {kind: sensor_false_negative, count: 2, sensor: DetectObject}
    goal:
      all:
        - object_found: {object: box_2, location: shelf_d}
        - at: packing
    limits: {sim_seconds: 37}
goal:
  at: packing
limits: {sim_seconds: 37, ticks: 800}
reference: reference/nav-hard-06.xml
