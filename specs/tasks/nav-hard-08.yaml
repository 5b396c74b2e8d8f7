id: nav-hard-08
domain: navigation
level: hard
world: warehouse
palette: mobile_base
actions: [MoveTo, IsBatteryLow, GoToDock, Charge]
description: >
  Pick up at shelf A and deliver to the packing station. The battery may not last the trip: when you get to
  shelf A, check it, and if it's below half, stop at the dock and charge fully before heading on to packing.
initial:
  robot: staging
structure:
  - order: [{action: MoveTo, location: shelf_a}, {action: IsBatteryLow}, {action: MoveTo, location: packing}]
  - condition_before: {condition: {action: IsBatteryLow}, action: {action: GoToDock}}
variants:
  - name: battery_fine
    initial: {battery: 0.9}
    goal:
      all:
        - visited: [shelf_a, packing]
        - at: packing
    limits: {sim_seconds: 36}
  - name: battery_low
    initial: {battery: 0.35}
    goal:
      all:
        - visited: [shelf_a, dock, packing]
        - at: packing
    limits: {sim_seconds: 57}
  - name: drain_spike_on_the_way
    initial: {battery: 0.75}
    faults: [{kind: battery_drain_spike, factor: 2, after_m: 3}]
    goal:
      all:
        - visited: [shelf_a, dock, packing]
        - at: packing
    limits: {sim_seconds: 55}
goal:
  at: packing
limits: {sim_seconds: 57, ticks: 1200}
reference: reference/nav-hard-08.xml
