id: manip-medium-06
domain: manipulation
level: medium
world: tabletop
palette: tabletop_manipulator
actions: [IsObjectOn, Pick, Stack]
description: >
  The small red cube belongs on top of the large blue cube. Check first: if it is already
  there, don't touch anything; otherwise take it from wherever it is and put it there.
initial:
  objects: [red_small, blue_large, yellow_large, blue_medium]
variants:
  - name: on_the_table
    goal:
      all:
        - stack: [blue_large, red_small]
        - holding_nothing: true
  - name: already_done
    initial:
      objects: {red_small: blue_large, blue_large: null, yellow_large: null, blue_medium: null}
    goal:
      all:
        - stack: [blue_large, red_small]
        - holding_nothing: true
        - arm_at: home
  - name: on_the_wrong_cube
    initial:
      objects: {red_small: yellow_large, blue_large: null, yellow_large: null, blue_medium: null}
    goal:
      all:
        - stack: [blue_large, red_small]
        - holding_nothing: true
goal:
  all:
    - stack: [blue_large, red_small]
    - holding_nothing: true
structure:
  - condition_before: {condition: {condition: IsObjectOn, object: red_small, target: blue_large}, action: {action: Pick, object: red_small}}
limits: {sim_seconds: 20, ticks: 400}
reference: reference/manip-medium-06.xml
