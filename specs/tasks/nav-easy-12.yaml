id: nav-easy-12
domain: navigation
level: easy
world: office
palette: mobile_base
actions: [MoveTo, GoToDock]
description: >
  Head back to the dock from the kitchen, but stop at the open-plan area on the way so the team can drop things on you.
initial:
  robot: kitchen
goal:
  all:
    - visited: [open_plan, dock]
    - at_dock: true
limits: {sim_seconds: 34, ticks: 800}
reference: reference/nav-easy-12.xml
