id: nav-hard-05
domain: navigation
level: hard
world: office
palette: mobile_base
tags: [novel_primitive]
actions: [MoveTo, RecoveryNode, RoundRobin, ClearEntireCostmap, Spin, BackUp, Wait]
description: >
  Drive to the kitchen. The planner has been unreliable today and the hallway may be blocked. Whenever the drive
  fails, run one recovery behaviour, taking them in turn (clear the costmap, spin a quarter turn, back up 30 cm,
  wait a second, then start over), and try again; allow up to five recoveries.
structure:
  - recovers: {action: MoveTo, location: kitchen}
  - uses: {action: RoundRobin}
  - uses: {action: ClearEntireCostmap}
variants:
  - name: flaky_planner
    faults: [{kind: planner_failure, count: 3}]
    limits: {sim_seconds: 28}
  - name: blocked_hallway
    faults:
      - {kind: planner_failure, count: 1}
      - {kind: corridor_blocked, corridor: hall_east}
    limits: {sim_seconds: 25}
  - name: very_flaky_planner
    faults: [{kind: planner_failure, count: 5}]
    limits: {sim_seconds: 29}
goal:
  at: kitchen
limits: {sim_seconds: 29, ticks: 700}
reference: reference/nav-hard-05.xml
