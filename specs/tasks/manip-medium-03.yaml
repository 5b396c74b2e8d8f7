id: manip-medium-03
domain: manipulation
level: medium
world: tabletop
palette: tabletop_manipulator
actions: [DetectObject, Pick, Place]
description: >
  Sort these cubes by size: both small cubes go into the green bin and both large cubes into
  the yellow bin; the medium cube stays where it is. Careful, one of the small cubes is sitting
  on top of a large one.
initial:
  objects: {red_small: null, yellow_small: red_large, red_large: null, blue_large: null, blue_medium: null}
variants:
  - name: yellow_on_red
  - name: red_on_blue
    initial:
      objects: {red_small: blue_large, yellow_small: null, red_large: null, blue_large: null, blue_medium: null}
goal:
  all:
    - sorted_by: {property: size, bins: {small: bin_green, large: bin_yellow}}
    - on: {object: blue_medium, target: spot_6}
    - holding_nothing: true
structure:
  - loop: {action: Pick}
  - order: [{action: Place, target: bin_green}, {action: Place, target: bin_yellow}]
limits: {sim_seconds: 45, ticks: 900}
reference: reference/manip-medium-03.xml
