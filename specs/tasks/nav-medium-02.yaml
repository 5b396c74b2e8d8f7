id: nav-medium-02
domain: navigation
level: medium
world: warehouse
palette: mobile_base
actions: [MoveTo, IsBatteryLow, GoToDock, Charge]
description: >
  Drive from shelf A to the packing station, but check the battery first: if it is below half, go to the dock and charge before setting off.
initial:
  robot: shelf_a
faults:
  - {kind: battery_low, level: 0.15}
goal:
  all:
    - at: packing
    - battery_above: 0.3
limits: {sim_seconds: 400, ticks: 8000}
reference: reference/nav-medium-02.xml
