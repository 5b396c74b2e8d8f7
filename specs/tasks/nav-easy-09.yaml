id: nav-easy-09
domain: navigation
level: easy
world: warehouse
palette: mobile_base
actions: [MoveTo]
description: >
  Starting from packing, inspect shelf C and then shelf D, and finish up waiting at the loading bay.
initial:
  robot: packing
goal:
  all:
    - visited: [shelf_c, shelf_d, loading]
    - at: loading
limits: {sim_seconds: 34, ticks: 800}
reference: reference/nav-easy-09.xml
