name: head_on
description: >
  A person walks towards the robot along its path (offset up to 0.5 m) in a 10 m wide hall, the
  most common encounter in an aisle. A robot that ignores people meets them head-on.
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
  - start: [{uniform: [7.0, 9.5]}, {uniform: [-0.5, 0.5]}]
    heading_rad: 3.1415927
    distance_m: 14.0
    speed_mps: {uniform: [0.8, 1.4]}
    start_delay_s: {uniform: [0.0, 1.5]}
    radius_m: {uniform: [0.22, 0.3]}
