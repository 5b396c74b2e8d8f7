# A 20 x 12 m warehouse split by a wall at x = 10. The short way between the
# west half (dock, racks A and B) and the east half (racks C and D, packing,
# loading) is sliding door A; the long way is the north passage at the top of
# the dividing wall. Tasks close or jam door A, block the north passage, or
# start the robot with too little charge to get anywhere without the dock.
world: warehouse
domain: navigation
description: >
  Warehouse floor with a dividing wall: door A is the short way from the dock
  side to packing, the north passage the long way round.
size: [20, 12]
resolution: 0.2
tolerance: 0.4
robot:
  start: dock
  radius: 0.25
  max_speed: 1.0
  sensor_range: 2.0
  reach: 1.5
  battery: {level: 1.0, drain_per_m: 0.02, charge_per_s: 0.1}
walls:
  - {from: [0, 0], to: [20, 0]}
  - {from: [20, 0], to: [20, 12]}
  - {from: [20, 12], to: [0, 12]}
  - {from: [0, 12], to: [0, 0]}
  # the dividing wall, with door A's doorway between y = 1.5 and 2.7
  - {from: [10, 0], to: [10, 1.5]}
  - {from: [10, 2.7], to: [10, 9.0]}
shelves:
  rack_a: {center: [4, 5.0], size: [4, 0.8], height: 1.6}
  rack_b: {center: [4, 7.6], size: [4, 0.8], height: 1.6}
  rack_c: {center: [15, 5.0], size: [4, 0.8], height: 1.6}
  rack_d: {center: [15, 7.6], size: [4, 0.8], height: 1.6}
doors:
  door_a: {from: [10, 1.5], to: [10, 2.7], open: true}
corridors:
  north_passage:
    from: [9.3, 9.0]
    to: [10.7, 11.9]
    description: the gap between the dividing wall and the north wall
dock: [1.2, 1.2, 0]
locations:
  shelf_a: [4, 4.0]
  shelf_b: [4, 8.6]
  shelf_c: [15, 4.0]
  shelf_d: [15, 8.6]
  door_a_west: [8.8, 2.1]
  door_a_east: [11.2, 2.1]
  packing: [18.5, 1.5]
  loading: [18.0, 10.5]
  staging: [2.5, 10.5]
waypoints:
  aisle_west: [7.5, 6.3]
  aisle_east: [12.0, 6.3]
  aisle_far_east: [18.5, 6.3]
boxes:
  box_1: {at: shelf_b, offset: [0, -0.8]}
  box_2: {at: shelf_c, offset: [0, 0.8]}
  box_3: {at: loading, offset: [0.7, 0.6]}
