id: manip-medium-05
domain: manipulation
level: medium
world: tabletop
palette: tabletop_manipulator
actions: [DetectObject, Pick, Place, MoveArmTo]
description: >
  There is one green cube somewhere on the table, and I don't know which size it is. Find it,
  put it in the green bin and leave the arm at the ready position.
variants:
  - name: green_medium_on_spot
    initial:
      objects: {red_small: null, green_medium: null, blue_large: null, yellow_small: null, red_large: null}
    goal:
      all:
        - in: {object: green_medium, bin: bin_green}
        - holding_nothing: true
        - arm_at: ready
  - name: green_small_on_spot
    initial:
      objects: {red_small: null, blue_large: null, yellow_small: null, red_large: null, green_small: null}
    goal:
      all:
        - in: {object: green_small, bin: bin_green}
        - holding_nothing: true
        - arm_at: ready
  - name: green_small_on_a_stack
    initial:
      objects: {red_small: null, blue_large: null, red_large: null, blue_medium: null, green_small: blue_large}
    goal:
      all:
        - in: {object: green_small, bin: bin_green}
        - holding_nothing: true
        - arm_at: ready
goal:
  all:
    - holding_nothing: true
    - arm_at: ready
structure:
  - uses: {action: DetectObject, color: green}
  - order: [{action: DetectObject}, {action: Pick}, {action: Place, target: bin_green}, {action: MoveArmTo, pose: ready}]
limits: {sim_seconds: 20, ticks: 400}
reference: reference/manip-medium-05.xml
