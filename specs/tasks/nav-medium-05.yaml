id: nav-medium-05
domain: navigation
level: medium
world: warehouse
palette: mobile_base
actions: [MoveTo, DetectObject]
description: >
  Find box 2 and tell me where it is. It should be on shelf C, so look there first; if it isn't there, go and look
  at shelf D.
initial:
  robot: packing
structure:
  - fallback_guards: {action: DetectObject, object: box_2}
  - order: [{action: MoveTo, location: shelf_c}, {action: MoveTo, location: shelf_d}]
variants:
  - name: on_shelf_c
    faults: []
    goal:
      object_found: {object: box_2, location: shelf_c}
    limits: {sim_seconds: 10}
  - name: moved_to_shelf_d
    faults: [{kind: object_displaced, object: box_2, to: shelf_d}]
    goal:
      object_found: {object: box_2, location: shelf_d}
    limits: {sim_seconds: 25}
goal:
  object_found: box_2
limits: {sim_seconds: 25, ticks: 600}
reference: reference/nav-medium-05.xml
