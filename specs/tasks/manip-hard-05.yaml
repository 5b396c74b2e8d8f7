id: manip-hard-05
domain: manipulation
level: hard
world: tabletop
palette: tabletop_manipulator
actions: [Pick, Place, Stack]
description: >
  The tower on spot 5 has its top two cubes the wrong way round. Swap them: the large red
  cube stays where it is at the bottom, the small yellow cube goes in the middle and the
  medium green cube on top. Park cubes on any free spot while you rearrange. The gripper
  slips now and then: when a grasp slips, try it again, up to three times.
initial:
  objects: {red_large: null, green_medium: red_large, yellow_small: green_medium, blue_medium: null}
variants:
  - name: good_grip
  - name: worn_gripper
    faults:
      - {kind: grasp_slip, object: yellow_small, attempt: [1, 3]}
      - {kind: grasp_slip, object: green_medium, attempt: [1, 3]}
goal:
  all:
    - stack: [red_large, yellow_small, green_medium]
    - on: {object: red_large, target: spot_5}
    - holding_nothing: true
structure:
  - retry_around: {action: Pick, object: yellow_small}
  - retry_around: {action: Pick, object: green_medium}
  - order: [{action: Stack, object: yellow_small, on: red_large}, {action: Stack, object: green_medium, on: yellow_small}]
limits: {sim_seconds: 60, ticks: 1200}
reference: reference/manip-hard-05.xml
