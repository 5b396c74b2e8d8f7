id: manip-hard-06
domain: manipulation
level: hard
world: tabletop
palette: tabletop_manipulator
tags: [novel_primitive]
actions: [IsBinFull, DetectObject, Pick, Place, MoveArmTo]
description: >
  Fill up the yellow bin with cubes from the table, any colour, until it's full (it holds
  four). It may already have some cubes in it, or be full already, so keep checking how full
  it is and stop as soon as it can't take any more; whatever doesn't fit stays on the table.
  Then send the arm home, empty-handed.
variants:
  - name: two_already_in
    initial:
      objects: {yellow_small: bin_yellow, yellow_large: bin_yellow, red_small: null, blue_medium: null,
                green_small: null}
    goal:
      all:
        - holding_nothing: true
        - arm_at: home
        - any:
            - all: [{in: {object: red_small, bin: bin_yellow}}, {in: {object: blue_medium, bin: bin_yellow}}, {on: {object: green_small, target: spot_7}}]
            - all: [{in: {object: red_small, bin: bin_yellow}}, {in: {object: green_small, bin: bin_yellow}}, {on: {object: blue_medium, target: spot_6}}]
            - all: [{in: {object: blue_medium, bin: bin_yellow}}, {in: {object: green_small, bin: bin_yellow}}, {on: {object: red_small, target: spot_1}}]
  - name: one_already_in
    initial:
      objects: {yellow_small: bin_yellow, red_small: null, green_medium: null, blue_large: null,
                blue_medium: null}
    goal:
      all:
        - holding_nothing: true
        - arm_at: home
        - any:
            - all: [{in: {object: red_small, bin: bin_yellow}}, {in: {object: green_medium, bin: bin_yellow}}, {in: {object: blue_large, bin: bin_yellow}}, {on: {object: blue_medium, target: spot_6}}]
            - all: [{in: {object: red_small, bin: bin_yellow}}, {in: {object: green_medium, bin: bin_yellow}}, {in: {object: blue_medium, bin: bin_yellow}}, {on: {object: blue_large, target: spot_3}}]
            - all: [{in: {object: red_small, bin: bin_yellow}}, {in: {object: blue_large, bin: bin_yellow}}, {in: {object: blue_medium, bin: bin_yellow}}, {on: {object: green_medium, target: spot_2}}]
            - all: [{in: {object: green_medium, bin: bin_yellow}}, {in: {object: blue_large, bin: bin_yellow}}, {in: {object: blue_medium, bin: bin_yellow}}, {on: {object: red_small, target: spot_1}}]
  - name: already_full
    initial:
      objects: {yellow_small: bin_yellow, yellow_large: bin_yellow, green_small: bin_yellow,
                red_large: bin_yellow, red_small: null, blue_medium: null}
    goal:
      all:
        - holding_nothing: true
        - arm_at: home
        - on: {object: red_small, target: spot_1}
        - on: {object: blue_medium, target: spot_6}
goal:
  all:
    - holding_nothing: true
    - arm_at: home
structure:
  - loop: {action: Place, target: bin_yellow}
  - condition_before: {condition: {condition: IsBinFull, bin: bin_yellow}, action: {action: Pick}}
limits: {sim_seconds: 40, ticks: 800}
reference: reference/manip-hard-06.xml
