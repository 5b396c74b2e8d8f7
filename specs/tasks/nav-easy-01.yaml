id: nav-easy-01
domain: navigation
level: easy
world: office
palette: mobile_base
actions: [MoveTo]
description: >
  Do an inspection round: first room 101, then the meeting room, and finish in the kitchen.
goal:
  visited: {locations: [room_101, meeting, kitchen], ordered: true}
limits: {sim_seconds: 180, ticks: 4000}
reference: reference/nav-easy-01.xml
