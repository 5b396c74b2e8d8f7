id: nav-medium-01
domain: navigation
level: medium
world: warehouse
palette: mobile_base
actions: [MoveTo, IsDoorOpen, OpenDoor]
description: >
  Bring the robot to the packing station. The short way is through door A; if that door is shut and will not open, go round by the north passage instead.
variants:
  - name: door_open
    faults: []
    limits: {sim_seconds: 30}
  - name: door_shut_but_opens
    faults: [{kind: door_closed, door: door_a}]
    goal:                   # a door that opens is to be opened, not avoided
      all:
        - at: packing
        - door_open: door_a
    limits: {sim_seconds: 32}
  - name: door_jammed
    faults: [{kind: door_jammed, door: door_a}]
goal:
  at: packing
limits: {sim_seconds: 240, ticks: 5000}
reference: reference/nav-medium-01.xml
