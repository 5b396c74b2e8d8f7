id: nav-medium-04
domain: navigation
level: medium
world: warehouse
palette: mobile_base
actions: [MoveTo, IsBatteryLow, GoToDock, Charge]
description: >
  Send the robot from staging over to the loading bay. If its battery is under 25%, though, don't attempt the trip:
  have it go to the dock and charge up fully instead.
initial:
  robot: staging
structure:
  - condition_before: {condition: {action: IsBatteryLow}, action: {action: MoveTo, location: loading}}
  - condition_before: {condition: {action: IsBatteryLow}, action: {action: GoToDock}}
variants:
  - name: battery_fine
    initial: {battery: 0.8}
    goal:
      at: loading
    limits: {sim_seconds: 21}
  - name: battery_low
    initial: {battery: 0.2}
    goal:
      all:
        - at_dock: true
        - battery_above: 0.95
    limits: {sim_seconds: 27}
goal:
  at: loading
limits: {sim_seconds: 27, ticks: 600}
reference: reference/nav-medium-04.xml
