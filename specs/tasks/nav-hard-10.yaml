id: nav-hard-10
domain: navigation
level: hard
world: warehouse
palette: mobile_base
tags: [novel_primitive]
actions: [MoveTo, RecoveryNode, IsStuck, Wait]
description: >
  Take the robot from staging to the loading bay. If it gets stuck on the way because something is in the way,
  send it round to the west side of door A and carry on to the loading bay from there; if the planner just
  fails to find a path, wait a second and try again. Allow up to three retries.
initial:
  robot: staging
structure:
  - recovers: {action: MoveTo, location: loading}
  - condition_before: {condition: {action: IsStuck}, action: {action: MoveTo, location: door_a_west}}
variants:
  - name: planner_glitch
    faults: [{kind: planner_failure, count: 1}]
    goal:
      all:
        - at: loading
        - not: {visited: [door_a_west]}    # a planner glitch calls for a wait, not the detour
    limits: {sim_seconds: 23}
  - name: north_passage_blocked
    faults: [{kind: corridor_blocked, corridor: north_passage}]
    goal:
      all:
        - visited: [door_a_west, loading]
        - at: loading
    limits: {sim_seconds: 41}
  - name: glitch_and_blocked
    faults:
      - {kind: planner_failure, count: 1}
      - {kind: corridor_blocked, corridor: north_passage}
    goal:
      all:
        - visited: [door_a_west, loading]
        - at: loading
    limits: {sim_seconds: 42}
goal:
  at: loading
limits: {sim_seconds: 42, ticks: 900}
reference: reference/nav-hard-10.xml
