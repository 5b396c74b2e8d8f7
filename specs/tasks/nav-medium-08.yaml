id: nav-medium-08
domain: navigation
level: medium
world: office
palette: mobile_base
actions: [MoveTo, IsDoorOpen]
description: >
  From the kitchen, make the deliveries to room 101 and then to the meeting room. Room 101 is sometimes locked, so
  check its door before you set off: if it's shut, skip room 101 and go straight on to the meeting room.
initial:
  robot: kitchen
structure:
  - condition_before: {condition: {action: IsDoorOpen, door: door_101}, action: {action: MoveTo, location: room_101}}
  - fallback_guards: {action: MoveTo, location: room_101}
variants:
  - name: door_open
    faults: []
    goal:
      all:
        - visited: [room_101, meeting]
        - at: meeting
    limits: {sim_seconds: 39}
  - name: room_101_locked
    faults: [{kind: door_jammed, door: door_101}]
    goal:
      at: meeting
    limits: {sim_seconds: 12}
goal:
  at: meeting
limits: {sim_seconds: 39, ticks: 800}
reference: reference/nav-medium-08.xml
