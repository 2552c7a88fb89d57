name: group_crossing
description: >
  Three people abreast (in a row along the robot's path) cross from the right at 0.9-1.3 m/s,
  timed to meet the robot.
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
pedestrians:
  - {start: [4.6, -4.0], heading_rad: 1.5707963, distance_m: 9.0, speed_mps: 1.1, start_delay_s: {uniform: [2.0, 4.0]}, radius_m: 0.28}
  - {start: [5.4, -4.1], heading_rad: 1.5707963, distance_m: 9.0, speed_mps: 1.1, start_delay_s: {uniform: [2.0, 4.0]}, radius_m: 0.28}
  - {start: [6.2, -4.0], heading_rad: 1.5707963, distance_m: 9.0, speed_mps: 1.1, start_delay_s: {uniform: [2.0, 4.0]}, radius_m: 0.28}
