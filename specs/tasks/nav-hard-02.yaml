id: nav-hard-02
domain: navigation
level: hard
world: warehouse
palette: mobile_base
actions: [MoveTo, IsBatteryLow, GoToDock, Charge, IsDoorOpen, OpenDoor]
description: >
  Get the robot from shelf A to the packing station. Check the battery before you set off: if it's below half,
  charge up at the dock first. Then go by door A: if the door is shut, open it, and if it's jammed, go round by
  the north passage instead.
initial:
  robot: shelf_a
structure:
  - condition_before: {condition: {action: IsBatteryLow}, action: {action: MoveTo, location: door_a_west}}
  - fallback_guards: {action: OpenDoor, door: door_a}
  - fallback_guards: {action: MoveTo, location: door_a_west}
variants:
  - name: charged_door_open
    initial: {battery: 0.9}
    faults: []
    limits: {sim_seconds: 23}
  - name: low_door_shut
    initial: {battery: 0.3}
    faults: [{kind: door_closed, door: door_a}]
    goal:
      all:
        - at: packing
        - battery_above: 0.3
    limits: {sim_seconds: 45}
  - name: charged_door_jammed
    initial: {battery: 0.9}
    faults: [{kind: door_jammed, door: door_a}]
    limits: {sim_seconds: 41}
  - name: low_door_jammed
    initial: {battery: 0.3}
    faults: [{kind: door_jammed, door: door_a}]
    goal:
      all:
        - at: packing
        - battery_above: 0.3
    limits: {sim_seconds: 60}
goal:
  at: packing
limits: {sim_seconds: 60, ticks: 1300}
reference: reference/nav-hard-02.xml
