id: nav-hard-01
domain: navigation
level: hard
world: warehouse
palette: mobile_base
actions: [ComputePathToPose, FollowPath, ClearEntireCostmap, RecoveryNode]
description: >
  Plan a path from the staging area to the loading bay and follow it. Something may be blocking the north passage: if following the path fails, clear the costmap and plan again, at most twice.
initial:
  robot: staging
faults:
  - {kind: corridor_blocked, corridor: north_passage}
goal:
  at: loading
limits: {sim_seconds: 300, ticks: 6000}
reference: reference/nav-hard-01.xml
