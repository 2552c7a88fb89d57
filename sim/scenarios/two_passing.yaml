name: two_passing
description: >
  Two people walking towards each other on parallel lines 1 m apart, passing right in front of a
  robot that waits: the tracker must keep their ids apart.
timeout_s: 12
robot:
  start: [0.0, 0.0, 0.0]
  goal: [0.0, 0.0]
  goal_tolerance_m: 0.25
world:
  bounds: [-2.0, -6.0, 10.0, 6.0]
pedestrians:
  - start: [3.0, -4.0]
    heading_rad: 1.5707963
    distance_m: 8.0
    speed_mps: {uniform: [1.0, 1.3]}
  - start: [4.0, 4.0]
    heading_rad: -1.5707963
    distance_m: 8.0
    speed_mps: {uniform: [1.0, 1.3]}
