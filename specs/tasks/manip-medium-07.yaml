id: manip-medium-07
domain: manipulation
level: medium
world: tabletop
palette: tabletop_manipulator
actions: [Pick, Place, IsBinFull]
description: >
  Put the small red cube in the red bin. The red bin may already be full, so check it
  first; if there's no room left, set the cube down in zone A instead.
variants:
  - name: bin_has_room
    initial:
      objects: {red_small: null, green_medium: null, blue_large: null, red_large: bin_red}
    goal:
      all:
        - in: {object: red_small, bin: bin_red}
        - holding_nothing: true
  - name: bin_full
    initial:
      objects: {red_small: null, green_medium: null, blue_large: null, red_large: bin_red,
                blue_medium: bin_red, green_small: bin_red, yellow_small: bin_red}
    goal:
      all:
        - on: {object: red_small, target: zone_a}
        - holding_nothing: true
goal:
  holding_nothing: true
structure:
  - condition_before: {condition: {condition: IsBinFull, bin: bin_red}, action: {action: Place, target: zone_a}}
  - fallback_guards: {condition: IsBinFull, bin: bin_red}
limits: {sim_seconds: 20, ticks: 400}
reference: reference/manip-medium-07.xml
