id: nav-easy-05
domain: navigation
level: easy
world: office
palette: mobile_base
actions: [MoveTo]
description: >
  Patrol the hallway once: go out to its west end, walk all the way to the east end, and come back to the west end.
goal:
  visited: [hall_west, hall_east_end, hall_west]
limits: {sim_seconds: 50, ticks: 1100}
reference: reference/nav-easy-05.xml
