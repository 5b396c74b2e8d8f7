id: nav-medium-10
domain: navigation
level: medium
world: office
palette: mobile_base
actions: [MoveTo]
description: >
  Go to the kitchen. If the east end of the hallway turns out to be blocked, go into the open-plan room and on to
  the kitchen from there.
structure:
  - fallback_guards: {action: MoveTo, location: kitchen}
variants:
  - name: hallway_clear
    faults: []
    goal:
      at: kitchen
    limits: {sim_seconds: 23}
  - name: hallway_blocked
    faults: [{kind: corridor_blocked, corridor: hall_east}]
    goal:
      all:
        - visited: [open_plan, kitchen]
        - at: kitchen
    limits: {sim_seconds: 32}
goal:
  at: kitchen
limits: {sim_seconds: 32, ticks: 700}
reference: reference/nav-medium-10.xml
