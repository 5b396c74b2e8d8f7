id: manip-hard-02
domain: manipulation
level: hard
world: tabletop
palette: tabletop_manipulator
actions: [Pick, Place]
description: >
  Put the small red cube in the red bin. If the small red cube isn't on the table, put the
  large red cube in instead and leave the small one be. The gripper is slipping today, so
  when a grasp slips, try again, up to three times per cube.
initial:
  objects: [red_small, red_large, blue_medium, yellow_small]
variants:
  - name: small_slips_once
    faults:
      - {kind: grasp_slip, object: red_small, attempt: 1}
    goal:
      all:
        - in: {object: red_small, bin: bin_red}
        - on: {object: red_large, target: spot_5}
        - holding_nothing: true
  - name: small_slips_twice
    faults:
      - {kind: grasp_slip, object: red_small, attempt: [1, 2]}
    goal:
      all:
        - in: {object: red_small, bin: bin_red}
        - on: {object: red_large, target: spot_5}
        - holding_nothing: true
  - name: small_missing_large_slips
    faults:
      - {kind: object_missing, object: red_small}
      - {kind: grasp_slip, object: red_large, attempt: 1}
    goal:
      all:
        - in: {object: red_large, bin: bin_red}
        - holding_nothing: true
goal:
  holding_nothing: true
structure:
  - retry_around: {action: Pick, object: red_small}
  - retry_around: {action: Pick, object: red_large}
  - fallback_guards: {action: Pick, object: red_small}
limits: {sim_seconds: 30, ticks: 600}
reference: reference/manip-hard-02.xml
