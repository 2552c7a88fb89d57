name: crossing_fast
description: >
  Two people cross the robot's straight path at 1.2-1.5 m/s, one from each side, timed to reach
  the path about when the robot does.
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
  - start: [{uniform: [4.0, 5.0]}, -4.0]
    heading_rad: 1.5707963
    distance_m: 8.0          # then stands still
    speed_mps: {uniform: [1.2, 1.5]}
    start_delay_s: {uniform: [2.0, 4.0]}
    radius_m: 0.3
  - start: [{uniform: [7.5, 8.5]}, 4.0]
    heading_rad: -1.5707963
    distance_m: 8.0          # then stands still
    speed_mps: {uniform: [1.2, 1.5]}
    start_delay_s: {uniform: [6.0, 8.0]}
    radius_m: 0.3
