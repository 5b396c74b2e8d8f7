# A wheeled mobile base on a mapped floor. Ports typed `location`, `door` and
# `object` are world-bound: a task's world supplies their values, so
# `MoveTo location="kitchen"` is rejected in a world without a kitchen.
palette: mobile_base
description: A wheeled base that drives between the named locations of a mapped floor, with Nav2-style planning, recovery and battery primitives.
nodes:
  MoveTo:
    kind: action
    description: Plan a path to a named location and drive there; FAILURE if no path exists or the way is blocked.
    ports:
      location: {type: location, required: true, description: "Named location to drive to."}
  ComputePathToPose:
    kind: action
    description: Plan a path from the robot's pose to a goal location over the occupancy grid.
    ports:
      goal: {type: location, required: true, description: "Goal location."}
      path: {direction: output, type: Path, description: "The planned path."}
      planner_id: {type: {enum: [AStar, Dijkstra]}, default: AStar, description: "Search algorithm used by the planner."}
  FollowPath:
    kind: action
    description: Track a planned path with the base controller until the end is reached; FAILURE on collision or blockage.
    ports:
      path: {type: Path, required: true, description: "Path to follow, usually from ComputePathToPose."}
      controller_id: {type: {enum: [PurePursuit, Stanley]}, default: PurePursuit, description: "Path-tracking controller."}
  Spin:
    kind: action
    description: Rotate in place by an angle, to look around or free the base.
    ports:
      spin_dist: {type: double, unit: rad, default: 1.57, description: "Angle to rotate in radians."}
  BackUp:
    kind: action
    description: Drive straight backwards a short distance.
    ports:
      backup_dist: {type: double, unit: m, default: 0.3, description: "Distance in metres."}
      backup_speed: {type: double, unit: m/s, default: 0.1, description: "Speed in metres per second."}
  Wait:
    kind: action
    description: Stay still for a while, e.g. to let an obstacle move away.
    ports:
      wait_duration: {type: double, unit: s, default: 1.0, description: "Time to wait in seconds."}
  ClearEntireCostmap:
    kind: action
    description: Forget the obstacles the planner has learned, so blocked cells can be tried again.
  IsBatteryLow:
    kind: condition
    description: SUCCESS when the battery charge is below the threshold.
    ports:
      min_battery: {type: double, unit: fraction, default: 0.2, description: "Threshold as a fraction of full charge, 0 to 1."}
  GoToDock:
    kind: action
    description: Drive to the charging dock.
  Charge:
    kind: action
    description: Charge at the dock until the battery is full; FAILURE if the robot is not docked.
    after: {GoToDock: []}     # set-up step: the robot drove to the dock first
  IsDoorOpen:
    kind: condition
    description: SUCCESS when the door is open.
    ports:
      door: {type: door, required: true, description: "Door to check."}
  OpenDoor:
    kind: action
    description: Open a closed door in front of the robot; FAILURE if it is jammed or out of reach.
    after: {MoveTo: []}       # set-up step: the robot drove up to the door first
    ports:
      door: {type: door, required: true, description: "Door to open."}
  DetectObject:
    kind: action
    description: Look for an object from the current position; SUCCESS and its location when it is seen.
    ports:
      object: {type: object, required: true, description: "Object to look for."}
      location: {direction: output, type: location, description: "Where the object was seen."}
  IsObjectAt:
    kind: condition
    description: SUCCESS when the object is known to be at the location.
    ports:
      object: {type: object, required: true, description: "Object to check."}
      location: {type: location, required: true, description: "Location to check."}
  GoalReached:
    kind: condition
    description: SUCCESS when the robot is at the goal location.
    ports:
      goal: {type: location, required: true, description: "Location to compare with the robot's position."}
  IsStuck:
    kind: condition
    description: SUCCESS when the base has not made progress for a while.
  RecoveryNode:
    kind: control
    description: Tick the first child; when it fails, tick the second (the recovery) and retry the first, up to number_of_retries times.
    children: 2
    ports:
      number_of_retries: {type: int, default: 1, description: "Recoveries allowed before giving up."}
  PipelineSequence:
    kind: control
    description: Re-tick every child that already succeeded while a later child is running, so that upstream results stay fresh.
  RoundRobin:
    kind: control
    description: Tick children in turn, starting after the last one that ran, until one succeeds.
    ports:
      wrap_around: {type: bool, default: false, description: "After the last child fails, start again from the first instead of failing."}
  RateController:
    kind: decorator
    description: Tick the child at most at the given frequency.
    ports:
      hz: {type: double, unit: Hz, default: 10.0, description: "Tick frequency in hertz."}
  DistanceController:
    kind: decorator
    description: Tick the child each time the robot has travelled the given distance.
    ports:
      distance: {type: double, unit: m, default: 1.0, description: "Distance between ticks in metres."}
  SingleTrigger:
    kind: decorator
    description: Tick the child only once; afterwards return FAILURE.
