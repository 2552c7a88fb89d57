name: crossing_walk
description: >
  The paper's physical experiment: the robot drives 10 m straight from A to B in a factory hall
  while a person crosses from the lateral front at about 1.0 m/s.
timeout_s: 35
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
  - start: [{uniform: [5.5, 6.5]}, -3.0]
    heading_rad: 1.5707963
    distance_m: 7.0          # then stands still
    speed_mps: {uniform: [0.9, 1.1]}
    start_delay_s: {uniform: [3.5, 5.5]}
    radius_m: 0.3
