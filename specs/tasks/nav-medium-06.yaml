id: nav-medium-06
domain: navigation
level: medium
world: office
palette: mobile_base
actions: [MoveTo, IsDoorOpen, OpenDoor]
description: >
  Bring the robot out of the meeting room and back to reception. The meeting room door may have been shut: if it
  is, open it; if it's jammed, leave through the kitchen door instead.
initial:
  robot: meeting
structure:
  - fallback_guards: {action: OpenDoor, door: door_meeting}
  - condition_before: {condition: {action: IsDoorOpen, door: door_meeting}, action: {action: MoveTo, location: reception}}
variants:
  - name: door_open
    faults: []
    limits: {sim_seconds: 15}
  - name: door_shut
    faults: [{kind: door_closed, door: door_meeting}]
    limits: {sim_seconds: 17}
  - name: door_jammed
    faults: [{kind: door_jammed, door: door_meeting}]
    limits: {sim_seconds: 30}
goal:
  at: reception
limits: {sim_seconds: 30, ticks: 700}
reference: reference/nav-medium-06.xml
