# The encounter families of `dompi bench encounters` (sim/encounters/). Each family lists the
# layouts it is drawn in and the ranges of its parameters; every episode draws its own values
# ([lo, hi] is uniform, a list of names is a choice). The builders in families.py turn them into
# people timed to meet a robot that drives the route at the planner's top speed: one that ignores
# people really meets them. Change a range here, not in the code.

layouts:
  hall:      {width_m: [8.0, 12.0], length_m: [10.0, 14.0], l_shape: 0.3}
  corridor:  {width_m: [1.8, 2.6], length_m: [10.0, 14.0], l_shape: 0.3}
  aisle:     {width_m: [2.0, 2.8], length_m: [10.0, 14.0], shelf_depth_m: [0.8, 1.2],
              shelf_length_m: [2.5, 4.5], cross_aisle_m: [1.2, 1.8], l_shape: 0.0}

timing:
  robot_speed_mps: 0.8          # the planners' v_max: the robot that ignores people
  robot_start_delay_s: 0.4      # acceleration and motor lag before it cruises
  meet_jitter_s: [-0.5, 0.5]    # the person reaches the meeting point this much off the robot
  radius_m: [0.22, 0.3]         # every person's body radius
  jitter_mps: [0.0, 0.05]       # every person's per-step velocity noise
  cross_aisle_half_m: 0.8       # half the width of a cross-aisle a family asks for

families:
  head_on:
    layouts: [hall, corridor, aisle]
    offset_m: [-0.5, 0.5]       # lateral offset of the person's line from the route
    speed_mps: [0.6, 1.4]
    start_ahead_m: [6.0, 9.5]   # where they start, along the route
  overtaking:
    layouts: [hall, corridor, aisle]
    offset_m: [-0.4, 0.4]
    speed_mps: [0.3, 0.6]
    start_ahead_m: [1.8, 4.0]
  overtaken:
    layouts: [hall, corridor, aisle]
    offset_m: [0.45, 0.9]       # they mean to pass beside the robot's line (either side)
    speed_mps: [1.1, 1.5]
    start_behind_m: [1.2, 2.5]  # behind the robot's centre, along the route
    wall_gap_m: 0.1             # at least this between their shoulder and a wall
  crossing:
    layouts: [hall, aisle]
    angle_deg: [45.0, 135.0]    # of their walk to the robot's heading
    speed_mps: [0.5, 1.6]
    meet_at_m: [3.0, 8.0]       # the meeting point, along the route
  emergence:
    layouts: [hall, aisle]
    warning_m: [0.8, 3.0]       # robot front to the person's edge, along the route, at first sight
    speed_mps: [0.8, 1.4]
    occluder_gap_m: [0.8, 1.4]  # route to the occluder's near side (hall)
    occluder_length_m: [1.5, 3.0]
    occluder_depth_m: [1.5, 3.0]
    meet_at_m: [4.0, 8.0]
  group:
    layouts: [hall]
    size: [2, 3, 4, 5]
    formation: [abreast, line]
    motion: [head_on, crossing]
    spacing_m: [0.7, 1.3]       # centre to centre
    speed_mps: [0.6, 1.3]
    angle_deg: [60.0, 120.0]
    offset_m: [-0.5, 0.5]
    meet_at_m: [3.5, 7.5]
  stop_and_go:
    layouts: [hall, aisle]
    angle_deg: [60.0, 120.0]
    speed_mps: [0.6, 1.3]
    stop_s: [1.0, 4.0]          # they stand this long on the route
    stop_offset_m: [-0.3, 0.3]  # where on the route's cross-section they stand
    meet_at_m: [3.5, 7.5]
  turning:
    layouts: [hall]
    lane_offset_m: [1.0, 1.8]   # they first walk head-on beside the route
    turn_deg: [45.0, 90.0]      # then turn across it
    speed_mps: [0.6, 1.3]
    meet_at_m: [3.5, 7.5]
  standing:
    layouts: [corridor, aisle]
    passage_m: [0.8, 1.2]       # the free width beside them: robot width + 2 × ≥ 0.15 m
    at_m: [4.0, 8.0]
  mixed:
    layouts: [hall]
    families: [head_on, crossing, overtaken, group, stop_and_go, turning]
    count: [2, 3]
