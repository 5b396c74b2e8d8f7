id: nav-easy-07
domain: navigation
level: easy
world: office
palette: mobile_base
actions: [MoveTo, GoToDock]
description: >
  Morning round from the dock: say hello at reception, then look in on the open-plan area, and go back to the dock.
initial:
  robot: dock
goal:
  all:
    - visited: [reception, open_plan]
    - returned_to_dock: true
limits: {sim_seconds: 44, ticks: 1000}
reference: reference/nav-easy-07.xml
