# Words for the synthetic descriptions (toolkit/synth/describe.py reads this file).
#
# values: how a world's named things are said. Each entry lists surface forms,
#   any of which the mention check (toolkit/synth/mentions.py) accepts; the first
#   is the most neutral. Names not listed fall back to a rule (shelf_a -> "shelf A").
# palettes: for each palette, for each node, jinja2 templates of an imperative phrase (actions)
#   or of a positive and a negative statement (conditions), with the node's ports
#   as variables (already rendered as words), `outputs`: how a {key} written by
#   one of its output ports is referred to later, and `cues`: the words (a regular
#   expression) the mention check requires when the node is in a tree.
values:
  dock: [the dock, the charging dock, the docking station]
  shelf_a: [shelf A]
  shelf_b: [shelf B]
  shelf_c: [shelf C]
  shelf_d: [shelf D]
  door_a_west: [the west side of door A, the spot just west of door A]
  door_a_east: [the east side of door A, the spot just east of door A]
  packing: [the packing station, the packing area]
  loading: [the loading bay, the loading area]
  staging: [the staging area]
  aisle_west: [the west aisle, the western aisle]
  aisle_east: [the east aisle, the eastern aisle]
  aisle_far_east: [the far east aisle, the far end of the east aisle]
  door_a: [door A]
  box_1: [box 1, box number 1]
  box_2: [box 2, box number 2]
  box_3: [box 3, box number 3]
  reception: [reception, the reception desk]
  room_101: [room 101]
  meeting: [the meeting room]
  kitchen: [the kitchen]
  open_plan: [the open-plan office, the open-plan area]
  hall_west: [the west end of the hall, the west hall]
  hall_middle: [the middle of the hall, the hall's midpoint]
  hall_east_end: [the east end of the hall, the far east end of the hall]
  door_101: [the door of room 101, the room 101 door]
  door_meeting: [the meeting room door, the door of the meeting room]
  door_kitchen: [the kitchen door, the door of the kitchen]
  parcel: [the parcel, the package]
  toolbox: [the toolbox]
  mug: [the mug, the coffee mug]
  home: [the home pose, the home position]
  ready: [the ready pose, the ready position]
  corner: [the corner, the corner of the table]
  zone_a: [zone A]
  zone_b: [zone B]
palettes:
  mobile_base:
    MoveTo:
      phrases:
        - "go to {{ location }}"
        - "drive to {{ location }}"
        - "head to {{ location }}"
        - "move to {{ location }}"
        - "navigate to {{ location }}"
        - "make the trip to {{ location }}"
      cues: "\\b(go|drive|head|move|navigate|make the trip|travel)\\b"
    ComputePathToPose:
      phrases:
        - "plan a path to {{ goal }}{% if planner_id %} with the {{ planner_id }} planner{% endif %}"
        - "compute a route to {{ goal }}{% if planner_id %} using {{ planner_id }}{% endif %}"
      outputs:
        path: [the planned path, that path, the route]
      cues: "\\b(plan|compute|route|path)"
    FollowPath:
      phrases:
        - "follow {{ path }}{% if controller_id %} with the {{ controller_id }} controller{% endif %}"
        - "drive along {{ path }}{% if controller_id %} using the {{ controller_id }} controller{% endif %}"
        - "track {{ path }}{% if controller_id %} ({{ controller_id }} controller){% endif %}"
      cues: "\\b(follow|along|track)"
    Spin:
      phrases:
        - "spin in place{% if spin_dist %} by {{ spin_dist }} radians{% endif %}"
        - "turn on the spot{% if spin_dist %} by {{ spin_dist }} rad{% endif %}"
        - "rotate in place{% if spin_dist %} {{ spin_dist }} radians{% endif %}"
      cues: "\\b(spin|turn|rotate)"
    BackUp:
      phrases:
        - "back up{% if backup_dist %} {{ backup_dist }} m{% endif %}{% if backup_speed %} at {{ backup_speed }} m/s{% endif %}"
        - "reverse{% if backup_dist %} {{ backup_dist }} metres{% else %} a little{% endif %}{% if backup_speed %} at {{ backup_speed }} m/s{% endif %}"
        - "drive backwards{% if backup_dist %} for {{ backup_dist }} m{% endif %}{% if backup_speed %} at {{ backup_speed }} m/s{% endif %}"
      cues: "\\b(back|reverse|backwards)\\b"
    Wait:
      phrases:
        - "wait{% if wait_duration %} {{ wait_duration }} seconds{% else %} a moment{% endif %}"
        - "pause{% if wait_duration %} for {{ wait_duration }} s{% else %} briefly{% endif %}"
        - "stay still{% if wait_duration %} for {{ wait_duration }} seconds{% else %} for a moment{% endif %}"
      cues: "\\b(wait|pause|stay still)"
    ClearEntireCostmap:
      phrases:
        - "clear the costmap"
        - "wipe the costmap"
        - "reset the costmap so old obstacles are forgotten"
      cues: "costmap"
    GoToDock:
      phrases:
        - "go back to the dock"
        - "return to the charging dock"
        - "drive to the dock"
      cues: "\\bdock"
    Charge:
      phrases:
        - "charge the battery"
        - "recharge"
        - "top up the battery"
      cues: "charge|top up"
    OpenDoor:
      phrases:
        - "open {{ door }}"
        - "push {{ door }} open"
        - "get {{ door }} open"
      cues: "\\bopen"
    DetectObject:
      phrases:
        - "look for {{ object }}"
        - "search for {{ object }}"
        - "try to spot {{ object }}"
      outputs:
        location: ["where {{ object }} was seen", "the spot where it found {{ object }}"]
      cues: "\\b(look|search|spot|find|detect)"
    IsBatteryLow:
      pos:
        - "the battery is low{% if min_battery %} (below {{ min_battery }}){% endif %}"
        - "the charge has dropped{% if min_battery %} below {{ min_battery }}{% else %} too far{% endif %}"
      neg:
        - "the battery is not low{% if min_battery %} (at least {{ min_battery }}){% endif %}"
        - "there is enough charge{% if min_battery %} (above {{ min_battery }}){% endif %}"
      cues: "battery|charge"
    IsDoorOpen:
      pos: ["{{ door }} is open", "{{ door }} is already open"]
      neg: ["{{ door }} is closed", "{{ door }} is shut"]
      cues: "\\b(open|closed|shut)\\b"
    IsObjectAt:
      pos: ["{{ object }} is at {{ location }}", "{{ object }} is already at {{ location }}"]
      neg: ["{{ object }} is not at {{ location }}", "{{ object }} is missing from {{ location }}"]
      cues: "\\bat\\b|missing"
    GoalReached:
      pos: ["the robot is at {{ goal }}", "it has reached {{ goal }}", "it is already at {{ goal }}"]
      neg: ["the robot is not yet at {{ goal }}", "it has not reached {{ goal }}"]
      cues: "\\b(at|reached)\\b"
    IsStuck:
      pos: ["the base is stuck", "the robot gets stuck", "it stops making progress"]
      neg: ["the base is not stuck", "the robot keeps making progress"]
      cues: "stuck|progress"
  tabletop_manipulator:
    MoveArmTo:
      phrases:
        - "move the arm to {{ pose }}"
        - "bring the gripper to {{ pose }}"
        - "send the arm to {{ pose }}"
      cues: "\\b(arm|gripper)\\b"
    OpenGripper:
      phrases: ["open the gripper", "open the fingers", "release the gripper"]
      cues: "open|release"
    CloseGripper:
      phrases: ["close the gripper", "close the fingers", "shut the gripper"]
      cues: "close|shut"
    Pick:
      phrases: ["pick up {{ object }}", "grasp {{ object }}", "grab {{ object }}", "lift {{ object }}"]
      cues: "\\b(pick|grasp|grab|lift)"
    Place:
      phrases:
        - "put {{ object }} {{ into }} {{ target }}"
        - "place {{ object }} {{ into }} {{ target }}"
        - "drop {{ object }} {{ into }} {{ target }}"
        - "set {{ object }} down {{ into }} {{ target }}"
      cues: "\\b(put|place|drop|set)"
    Stack:
      phrases:
        - "stack {{ object }} on {{ on }}"
        - "put {{ object }} on top of {{ on }}"
        - "set {{ object }} on top of {{ on }}"
      cues: "\\b(stack|on top)"
    IsHolding:
      pos: ["the gripper holds {{ object or 'something' }}", "{{ object or 'something' }} is in the gripper"]
      neg: ["the gripper does not hold {{ object or 'anything' }}", "{{ object or 'nothing' }} is not in the gripper"]
      cues: "hold|gripper"
    IsGripperEmpty:
      pos: ["the gripper is empty", "nothing is in the gripper"]
      neg: ["the gripper is not empty", "something is still in the gripper"]
      cues: "gripper"
    IsObjectOn:
      pos: ["{{ object }} is on {{ target }}", "{{ object }} already sits on {{ target }}"]
      neg: ["{{ object }} is not on {{ target }}", "{{ object }} is not yet on {{ target }}"]
      cues: "\\b(on|sits)\\b"
    IsObjectVisible:
      pos: ["{{ object }} is visible", "the camera can see {{ object }}"]
      neg: ["{{ object }} is not visible", "the camera cannot see {{ object }}"]
      cues: "visible|see"
    IsBinFull:
      pos: ["{{ bin }} is full", "{{ bin }} has no room left"]
      neg: ["{{ bin }} is not full", "{{ bin }} still has room"]
      cues: "full|room"
    DetectObject:
      phrases:
        - "find a {% if size and size != 'any' %}{{ size }} {% endif %}{% if color and color != 'any' %}{{ color }} {% endif %}cube"
        - "look for a {% if size and size != 'any' %}{{ size }} {% endif %}{% if color and color != 'any' %}{{ color }} {% endif %}cube on the table"
        - "detect a {% if size and size != 'any' %}{{ size }} {% endif %}{% if color and color != 'any' %}{{ color }} {% endif %}cube"
      outputs:
        object: [the cube it finds, that cube, the cube it found]
      cues: "\\b(find|look|detect|spot)"
# What a {key} filled in by a loop is called inside the loop body, by port type.
loop_item:
  location: [that location, the current stop]
  object: [that cube, the current cube]
  default: [the current item, that item]
