# A fixed arm with a two-finger gripper over a table. Ports typed `object` and
# `place` are world-bound: the task's world lists its cubes, bins and zones.
palette: tabletop_manipulator
description: A tabletop arm with a two-finger friction gripper that picks, places, stacks and sorts cubes into bins and zones.
nodes:
  MoveArmTo:
    kind: action
    description: Move the gripper to a named arm pose or above a named place; FAILURE if unreachable.
    ports:
      pose: {type: arm_pose, required: true, description: "Named pose (home, ready) or a place to hover over."}
  OpenGripper:
    kind: action
    description: Open the gripper fingers fully.
  CloseGripper:
    kind: action
    description: Close the fingers until they touch something or close completely.
  Pick:
    kind: action
    description: Reach the object, grasp it and lift it; FAILURE if it is out of reach or slips.
    ports:
      object: {type: object, required: true, description: "Object to pick up."}
  Place:
    kind: action
    description: Carry the held object to a place (bin, zone or table spot) and release it there.
    after: {Pick: [object]}   # set-up step: the object was picked up first
    ports:
      object: {type: object, required: true, description: "Object being held."}
      target: {type: place, required: true, description: "Where to put it."}
  Stack:
    kind: action
    description: Put the held object on top of another object; FAILURE if the top is occupied or the stack topples.
    after: {Pick: [object]}
    ports:
      object: {type: object, required: true, description: "Object being held."}
      on: {type: object, required: true, description: "Object to stack it on."}
  IsHolding:
    kind: condition
    description: SUCCESS when the gripper holds the object (or anything, when no object is given).
    ports:
      object: {type: object, description: "Object expected in the gripper."}
  IsGripperEmpty:
    kind: condition
    description: SUCCESS when the gripper holds nothing.
  IsObjectOn:
    kind: condition
    description: SUCCESS when the object rests on the target object, bin or zone.
    ports:
      object: {type: object, required: true, description: "Object to check."}
      target: {type: place, required: true, description: "Supporting object, bin or zone."}
  IsObjectVisible:
    kind: condition
    description: SUCCESS when the camera sees the object on the table.
    ports:
      object: {type: object, required: true, description: "Object to look for."}
  DetectObject:
    kind: action
    description: Find an object on the table by colour and size and name it; FAILURE if none matches.
    ports:
      color: {type: {enum: [red, green, blue, yellow, any]}, default: any, description: "Colour to look for."}
      size: {type: {enum: [small, medium, large, any]}, default: any, description: "Size to look for."}
      object: {direction: output, type: object, description: "Name of the object found."}
  IsBinFull:
    kind: condition
    description: SUCCESS when the bin cannot take another object.
    ports:
      bin: {type: place, required: true, description: "Bin to check."}
