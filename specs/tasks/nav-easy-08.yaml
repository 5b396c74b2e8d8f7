id: nav-easy-08
domain: navigation
level: easy
world: warehouse
palette: mobile_base
actions: [MoveTo]
description: >
  From the staging area, drive to the loading bay, then carry on down to the packing station.
initial:
  robot: staging
goal:
  all:
    - visited: [loading, packing]
    - at: packing
limits: {sim_seconds: 36, ticks: 800}
reference: reference/nav-easy-08.xml
