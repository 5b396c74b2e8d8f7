# A 16 x 10 m office: a hallway (y 4..6) with rooms on both sides. North:
# room 101, the meeting room and the kitchen (the meeting room and the kitchen
# also connect through a door); south: reception and an open-plan room with
# two openings onto the hallway, which is the way round when the east end of
# the hallway is blocked.
world: office
domain: navigation
description: >
  Office floor: a hallway with rooms on both sides; the open-plan room is the
  way round the east hallway, the kitchen door the way round the meeting-room door.
size: [16, 10]
resolution: 0.2
tolerance: 0.4
robot:
  start: reception
  radius: 0.25
  max_speed: 1.0
  sensor_range: 2.0
  battery: {level: 1.0, drain_per_m: 0.02, charge_per_s: 0.1}
walls:
  - {from: [0, 0], to: [16, 0]}
  - {from: [16, 0], to: [16, 10]}
  - {from: [16, 10], to: [0, 10]}
  - {from: [0, 10], to: [0, 0]}
  # north side of the hallway: door 101, meeting-room door, kitchen opening
  - {from: [0, 6], to: [2.0, 6]}
  - {from: [3.2, 6], to: [7.4, 6]}
  - {from: [8.6, 6], to: [13.0, 6]}
  - {from: [14.4, 6], to: [16, 6]}
  # south side of the hallway: reception opening, two open-plan openings
  - {from: [0, 4], to: [2.0, 4]}
  - {from: [3.6, 4], to: [6.2, 4]}
  - {from: [7.6, 4], to: [12.4, 4]}
  - {from: [13.8, 4], to: [16, 4]}
  # room partitions; the meeting room and the kitchen share a door
  - {from: [5, 6], to: [5, 10]}
  - {from: [11, 6], to: [11, 7.4]}
  - {from: [11, 8.6], to: [11, 10]}
  - {from: [5, 0], to: [5, 4]}
shelves:
  desk_1: {center: [9, 1.5], size: [2, 1], height: 0.75}
  desk_2: {center: [13.5, 1.2], size: [2, 1], height: 0.75}
  meeting_table: {center: [8, 8.6], size: [2.4, 1.0], height: 0.75}
doors:
  door_101: {from: [2.0, 6], to: [3.2, 6], open: true}
  door_meeting: {from: [7.4, 6], to: [8.6, 6], open: true}
  door_kitchen: {from: [11, 7.4], to: [11, 8.6], open: true}
corridors:
  hall_east:
    from: [9.4, 4.1]
    to: [10.4, 5.9]
    description: the hallway between the two open-plan openings
dock: [1.0, 1.0, 0]
locations:
  reception: [2.8, 2.0]
  room_101: [2.6, 8.0]
  meeting: [8.0, 7.4]
  kitchen: [13.7, 8.0]
  open_plan: [11.0, 2.8]
waypoints:
  hall_west: [1.2, 5.0]
  hall_middle: [6.0, 5.0]
  hall_east_end: [15.0, 5.0]
boxes:
  parcel: {at: reception, offset: [-0.9, 0.6]}
  toolbox: {at: meeting, offset: [0.6, 1.2]}
  mug: {at: kitchen, offset: [1.2, 0.8]}
