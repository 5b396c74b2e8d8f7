id: nav-hard-07
domain: navigation
level: hard
world: warehouse
palette: mobile_base
actions: [MoveTo, IsBatteryLow, GoToDock, Charge]
description: >
  Patrol shelf A, shelf B and then the staging area. The battery has been acting up, so keep an eye on it the
  whole way: the moment it drops under 60%, abandon the patrol, go straight back to the dock and charge it full.
structure:
  - reactive_check: {action: IsBatteryLow}
  - fallback_guards: {action: MoveTo, location: shelf_a}
variants:
  - name: battery_behaves
    faults: []
    goal:
      visited: [shelf_a, shelf_b, staging]
    limits: {sim_seconds: 28}
  - name: early_drain_spike
    faults: [{kind: battery_drain_spike, factor: 3, after_m: 4}]
    goal:
      all:
        - at_dock: true
        - battery_above: 0.95
    limits: {sim_seconds: 35}
  - name: late_drain_spike
    faults: [{kind: battery_drain_spike, factor: 3, after_m: 12}]
    goal:
      all:
        - at_dock: true
        - battery_above: 0.95
    limits: {sim_seconds: 50}
goal:
  at_dock: true
limits: {sim_seconds: 50, ticks: 1100}
reference: reference/nav-hard-07.xml
