id: nav-hard-03
domain: navigation
level: hard
world: office
palette: mobile_base
tags: [novel_primitive]
actions: [ComputePathToPose, FollowPath, PipelineSequence, RateController]
description: >
  Go to the kitchen and then on to the meeting room. People keep leaving things in the hallway and shutting doors,
  so don't just follow the first plan: keep replanning the path about once a second while you drive, on both legs.
structure:
  - uses: {action: PipelineSequence}
  - uses: {action: RateController}
  - order: [{action: ComputePathToPose, goal: kitchen}, {action: ComputePathToPose, goal: meeting}]
variants:
  - name: all_clear
    faults: []
    limits: {sim_seconds: 33}
  - name: hallway_blocked
    faults: [{kind: corridor_blocked, corridor: hall_east}]
    limits: {sim_seconds: 34}
  - name: kitchen_door_shut
    faults: [{kind: door_closed, door: door_kitchen}]
    limits: {sim_seconds: 41}
goal:
  all:
    - visited: [kitchen, meeting]
    - at: meeting
limits: {sim_seconds: 41, ticks: 900}
reference: reference/nav-hard-03.xml
