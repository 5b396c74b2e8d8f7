id: nav-easy-06
domain: navigation
level: easy
world: warehouse
palette: mobile_base
actions: [GoToDock, Charge]
description: >
  The robot is at shelf C with half a battery. Send it back to the dock and charge it up to full.
initial:
  robot: shelf_c
  battery: 0.5
goal:
  all:
    - at_dock: true
    - battery_above: 0.95
limits: {sim_seconds: 34, ticks: 800}
reference: reference/nav-easy-06.xml
