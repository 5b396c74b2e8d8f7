id: manip-medium-08
domain: manipulation
level: medium
world: tabletop
palette: tabletop_manipulator
actions: [IsObjectVisible, Pick, Place]
description: >
  Put the small yellow cube in the yellow bin. Someone may have left the medium green cube on
  top of it: if so, move the green cube out of the way into zone A first. If the yellow cube
  is uncovered, leave the green cube where it is.
initial:
  objects: [yellow_small, green_medium, red_large, blue_large]
variants:
  - name: uncovered
    goal:
      all:
        - in: {object: yellow_small, bin: bin_yellow}
        - on: {object: green_medium, target: spot_2}
        - holding_nothing: true
  - name: covered
    initial:
      objects: {yellow_small: null, green_medium: yellow_small, red_large: null, blue_large: null}
    goal:
      all:
        - in: {object: yellow_small, bin: bin_yellow}
        - on: {object: green_medium, target: zone_a}
        - holding_nothing: true
goal:
  in: {object: yellow_small, bin: bin_yellow}
structure:
  - fallback_guards: {condition: IsObjectVisible, object: yellow_small}
  - condition_before: {condition: {condition: IsObjectVisible, object: yellow_small}, action: {action: Pick, object: green_medium}}
limits: {sim_seconds: 25, ticks: 500}
reference: reference/manip-medium-08.xml
