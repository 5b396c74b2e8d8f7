id: nav-hard-09
domain: navigation
level: hard
world: warehouse
palette: mobile_base
actions: [MoveTo, IsDoorOpen, OpenDoor, GoToDock]
description: >
  Check shelf D and then shelf C, then bring the robot home to the dock. Go home through door A: if it's shut,
  open it, and if it's jammed, go round by the north passage.
initial:
  robot: aisle_east
structure:
  - fallback_guards: {action: OpenDoor, door: door_a}
  - fallback_guards: {action: MoveTo, location: door_a_east}
  - order: [{action: MoveTo, location: shelf_d}, {action: MoveTo, location: shelf_c}, {action: GoToDock}]
variants:
  - name: door_open
    faults: []
    limits: {sim_seconds: 46}
  - name: door_shut
    faults: [{kind: door_closed, door: door_a}]
    goal:                   # a door that opens is to be opened, not avoided
      all:
        - visited: [shelf_d, shelf_c, dock]
        - at_dock: true
        - door_open: door_a
    limits: {sim_seconds: 47}
  - name: door_jammed
    faults: [{kind: door_jammed, door: door_a}]
    limits: {sim_seconds: 62}
goal:
  all:
    - visited: [shelf_d, shelf_c, dock]
    - at_dock: true
limits: {sim_seconds: 62, ticks: 1300}
reference: reference/nav-hard-09.xml
