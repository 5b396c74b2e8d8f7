id: manip-hard-04
domain: manipulation
level: hard
world: tabletop
palette: tabletop_manipulator
actions: [DetectObject, Pick, Place, Stack, MoveArmTo]
description: >
  Tidy up, then build: every red cube goes into the red bin and every blue cube into the blue
  bin (two of each), and once they're away, put the medium green cube on top of the large
  yellow cube and send the arm home. Some cubes are piled on others: the small red one sits
  on the large blue one and the medium blue one on the large yellow one, so clear them in an
  order that works.
initial:
  objects: {red_small: blue_large, green_medium: null, blue_large: null, red_large: null,
            blue_medium: yellow_large, yellow_large: null}
goal:
  all:
    - sorted_by: {property: color, bins: {red: bin_red, blue: bin_blue}}
    - stack: [yellow_large, green_medium]
    - on: {object: yellow_large, target: spot_8}
    - holding_nothing: true
    - arm_at: home
structure:
  - loop: {action: Pick}
  - order: [{action: Place, target: bin_red}, {action: Place, target: bin_blue}, {action: Stack, object: green_medium, on: yellow_large}]
limits: {sim_seconds: 60, ticks: 1200}
reference: reference/manip-hard-04.xml
