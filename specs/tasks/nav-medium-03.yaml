id: nav-medium-03
domain: navigation
level: medium
world: office
palette: mobile_base
actions: [MoveTo]
description: >
  Take this parcel to the meeting room and then come back to reception. If the meeting room door is shut, don't
  wait around: drop it in room 101 instead, then come back here.
structure:
  - fallback_guards: {action: MoveTo, location: meeting}
  - order: [{action: MoveTo, location: meeting}, {action: MoveTo, location: room_101}, {action: MoveTo, location: reception}]
variants:
  - name: door_open
    faults: []
    goal:
      all:
        - visited: [meeting, reception]
        - at: reception
    limits: {sim_seconds: 31}
  - name: meeting_door_shut
    faults: [{kind: door_closed, door: door_meeting}]
    goal:
      all:
        - visited: [room_101, reception]
        - at: reception
    limits: {sim_seconds: 31}
goal:
  at: reception
limits: {sim_seconds: 31, ticks: 700}
reference: reference/nav-medium-03.xml
