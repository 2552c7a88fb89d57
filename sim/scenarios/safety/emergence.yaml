name: emergence
description: >
  A person steps out from behind a shelf 0.35 m beside the path, timed to reach the path about
  when the robot does: first seen 1-2.5 m ahead of the robot, at 1.0-1.4 m/s.
timeout_s: 40
robot:
  start: [0.0, 0.0, 0.0]
  goal: [10.0, 0.0]
  goal_tolerance_m: 0.25
world:
  bounds: [-2.0, -5.5, 13.0, 5.5]
  walls:
    - {from: [-1.5, -5.0], to: [12.5, -5.0]}
    - {from: [-1.5, 5.0], to: [12.5, 5.0]}
  boxes:
    - {center: [4.0, 1.6], size: [2.0, 2.0]}   # shelving: x 3.0-5.0, y 0.6-2.6
pedestrians:
  - start: [{uniform: [5.25, 5.6]}, 1.5]
    heading_rad: -1.5707963
    distance_m: 6.0
    speed_mps: {uniform: [1.0, 1.4]}
    start_delay_s: {uniform: [5.0, 6.3]}
    radius_m: 0.25
