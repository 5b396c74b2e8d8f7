id: nav-easy-04
domain: navigation
level: easy
world: office
palette: mobile_base
actions: [MoveTo]
description: >
  Run over to the kitchen and then come straight back here to reception.
goal:
  all:
    - visited: [kitchen, reception]
    - at: reception
limits: {sim_seconds: 48, ticks: 1100}
reference: reference/nav-easy-04.xml
