id: nav-medium-07
domain: navigation
level: medium
world: office
palette: mobile_base
actions: [MoveTo, DetectObject]
description: >
  The toolbox has gone missing. Look for it in the meeting room first, then in the kitchen, then in room 101, and
  report where you found it.
structure:
  - fallback_guards: {action: DetectObject, object: toolbox}
  - order: [{action: MoveTo, location: meeting}, {action: MoveTo, location: kitchen}, {action: MoveTo, location: room_101}]
variants:
  - name: in_meeting_room
    faults: []
    goal:
      object_found: {object: toolbox, location: meeting}
    limits: {sim_seconds: 16}
  - name: in_kitchen
    faults: [{kind: object_displaced, object: toolbox, to: kitchen}]
    goal:
      object_found: {object: toolbox, location: kitchen}
    limits: {sim_seconds: 26}
  - name: in_room_101
    faults: [{kind: object_displaced, object: toolbox, to: room_101}]
    goal:
      object_found: {object: toolbox, location: room_101}
    limits: {sim_seconds: 48}
goal:
  object_found: toolbox
limits: {sim_seconds: 48, ticks: 1000}
reference: reference/nav-medium-07.xml
