id: nav-easy-02
domain: navigation
level: easy
world: warehouse
palette: mobile_base
actions: [MoveTo]
description: >
  Take the robot off the dock and over to the packing station.
goal:
  at: packing
limits: {sim_seconds: 26, ticks: 600}
reference: reference/nav-easy-02.xml
