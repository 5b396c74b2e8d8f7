id: nav-easy-03
domain: navigation
level: easy
world: warehouse
palette: mobile_base
actions: [MoveTo, GoToDock]
description: >
  Quick stock check on the west side: stop at shelf A, then at shelf B, and park back on the dock when you're done.
goal:
  all:
    - visited: [shelf_a, shelf_b]
    - returned_to_dock: true
limits: {sim_seconds: 40, ticks: 900}
reference: reference/nav-easy-03.xml
