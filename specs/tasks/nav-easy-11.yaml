id: nav-easy-11
domain: navigation
level: easy
world: warehouse
palette: mobile_base
actions: [MoveTo]
description: >
  Walk the west aisle patrol twice over: the aisle west waypoint, then shelf B, and then the same again.
goal:
  visited: [aisle_west, shelf_b, aisle_west, shelf_b]
limits: {sim_seconds: 44, ticks: 1000}
reference: reference/nav-easy-11.xml
