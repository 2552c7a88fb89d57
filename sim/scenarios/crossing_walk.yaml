name: crossing_walk
description: >
  The paper's physical experiment: the robot drives 10 m straight from A to B in a factory hall
  while a person crosses from the lateral front at about 1.0 m/s. The person steps out from
  behind a shelving unit, so the first scan that sees them marks a real event: the response time
  runs from there.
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
  boxes:
    - {center: [4.4, -3.0], size: [2.8, 3.0]}   # shelving: x 3.0-5.8, y -4.5 to -1.5
pedestrians:
  - start: [{uniform: [6.1, 6.5]}, -4.5]
    heading_rad: 1.5707963
    distance_m: 8.5          # then stands still, out of the way
    speed_mps: {uniform: [0.9, 1.1]}
    start_delay_s: {uniform: [2.7, 4.7]}
    radius_m: 0.3
