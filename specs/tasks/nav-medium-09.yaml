id: nav-medium-09
domain: navigation
level: medium
world: warehouse
palette: mobile_base
actions: [MoveTo, IsObjectAt, GoToDock]
description: >
  Go up to the loading bay and check whether box 3 has arrived. If it's there, head down to the packing station
  so they know it's in; if it isn't, come back to the dock.
initial:
  robot: aisle_far_east
structure:
  - condition_before: {condition: {action: IsObjectAt, object: box_3}, action: {action: MoveTo, location: packing}}
  - fallback_guards: {action: IsObjectAt, object: box_3}
variants:
  - name: box_arrived
    faults: []
    goal:
      all:
        - object_found: {object: box_3, location: loading}
        - at: packing
    limits: {sim_seconds: 23}
  - name: box_not_there
    faults: [{kind: object_missing, object: box_3}]
    goal:
      all:
        - at_dock: true
        - visited: [loading, dock]
    limits: {sim_seconds: 38}
goal:
  at: packing
limits: {sim_seconds: 38, ticks: 800}
reference: reference/nav-medium-09.xml
