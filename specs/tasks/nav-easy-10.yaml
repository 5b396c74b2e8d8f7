id: nav-easy-10
domain: navigation
level: easy
world: office
palette: mobile_base
actions: [GoToDock]
description: >
  The robot is done in the kitchen; send it home to its dock.
initial:
  robot: kitchen
goal:
  returned_to_dock: true
limits: {sim_seconds: 27, ticks: 600}
reference: reference/nav-easy-10.xml
