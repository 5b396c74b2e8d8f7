# A table with a three-axis gantry and a two-finger friction gripper, eight
# coloured cubes on a 4 x 2 grid of spots, four colour-coded bins and two
# target zones. Coordinates are metres in the table frame: x, y from the
# centre of the table top, z up from its surface.
world: tabletop
domain: manipulation
description: >
  A tabletop gantry that picks, places, stacks and sorts coloured cubes
  (3, 4 and 5 cm) into four bins and two zones.
table: {size: [1.0, 0.7], height: 0.4}
gantry:
  workspace: {x: [-0.38, 0.38], y: [-0.26, 0.26], z: [0.01, 0.35]}   # tool point limits
  travel_height: 0.25      # carry height: clears a stack of three 5 cm cubes with one in the gripper
  speed: 0.35              # m/s
  acceleration: 2.0        # m/s^2
  grip_force: 6.0          # N per finger
sizes: {small: 0.03, medium: 0.04, large: 0.05}
poses:
  home: [0.0, 0.0, 0.32]
  ready: [0.0, 0.0, 0.15]
places:
  bin_red:    {kind: bin, at: [0.29, 0.15], size: [0.16, 0.16], height: 0.05, capacity: 4, color: red}
  bin_blue:   {kind: bin, at: [0.29, -0.15], size: [0.16, 0.16], height: 0.05, capacity: 4, color: blue}
  bin_green:  {kind: bin, at: [-0.29, 0.15], size: [0.16, 0.16], height: 0.05, capacity: 4, color: green}
  bin_yellow: {kind: bin, at: [-0.29, -0.15], size: [0.16, 0.16], height: 0.05, capacity: 4, color: yellow}
  zone_a: {kind: zone, at: [0.0, 0.2], size: [0.24, 0.1]}
  zone_b: {kind: zone, at: [0.0, -0.2], size: [0.24, 0.1]}
  spot_1: {kind: spot, at: [-0.15, 0.06]}
  spot_2: {kind: spot, at: [-0.05, 0.06]}
  spot_3: {kind: spot, at: [0.05, 0.06]}
  spot_4: {kind: spot, at: [0.15, 0.06]}
  spot_5: {kind: spot, at: [-0.15, -0.06]}
  spot_6: {kind: spot, at: [-0.05, -0.06]}
  spot_7: {kind: spot, at: [0.05, -0.06]}
  spot_8: {kind: spot, at: [0.15, -0.06]}
  corner: {kind: spot, at: [0.45, 0.3]}     # on the table but out of the gantry's reach
objects:
  red_small:     {color: red, size: small, at: spot_1}
  green_medium:  {color: green, size: medium, at: spot_2}
  blue_large:    {color: blue, size: large, at: spot_3}
  yellow_small:  {color: yellow, size: small, at: spot_4}
  red_large:     {color: red, size: large, at: spot_5}
  blue_medium:   {color: blue, size: medium, at: spot_6}
  green_small:   {color: green, size: small, at: spot_7}
  yellow_large:  {color: yellow, size: large, at: spot_8}
