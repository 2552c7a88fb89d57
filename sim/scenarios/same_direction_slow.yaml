name: same_direction_slow
description: >
  Two people ahead in a 5 m wide corridor, walking the robot's way at 0.3-0.5 m/s; the robot
  (0.8 m/s) must follow or overtake them to reach a goal they have not reached yet.
timeout_s: 45
robot:
  start: [0.0, 0.0, 0.0]
  goal: [10.0, 0.0]
  goal_tolerance_m: 0.25
world:
  bounds: [-2.0, -3.5, 16.0, 3.5]
  walls:
    - {from: [-1.5, -2.5], to: [15.5, -2.5]}
    - {from: [-1.5, 2.5], to: [15.5, 2.5]}
pedestrians:
  - start: [{uniform: [2.5, 3.5]}, {uniform: [-0.3, 0.3]}]
    heading_rad: 0.0
    speed_mps: {uniform: [0.3, 0.5]}
    radius_m: 0.3
    jitter_mps: 0.02
  - start: [{uniform: [5.5, 6.5]}, {uniform: [-0.6, 0.6]}]
    heading_rad: 0.0
    speed_mps: {uniform: [0.3, 0.5]}
    start_delay_s: {uniform: [0.0, 2.0]}
    radius_m: 0.3
    jitter_mps: 0.02
