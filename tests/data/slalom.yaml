name: slalom
description: >
  Static structure only, for the tracker: walls, boxes and pillars beside a lane the robot weaves
  along at 0.8 m/s, turning at ±1.5 rad/s (tests/tracker/test_static_while_driving.py and
  tests/integration/test_static_live.py drive it; nobody plans here).
timeout_s: 60
robot:
  start: [0.0, 0.0, 0.0]
  goal: [12.0, 0.0]
world:
  bounds: [-2.5, -4.0, 14.5, 4.0]
  walls:
    - {from: [-2.0, -3.5], to: [14.0, -3.5]}
    - {from: [-2.0, 3.5], to: [14.0, 3.5]}
    - {from: [-2.0, -3.5], to: [-2.0, 3.5]}
    - {from: [14.0, -3.5], to: [14.0, 3.5]}
  boxes:
    - {center: [3.0, 2.2], size: [1.0, 1.0]}
    - {center: [6.5, -2.3], size: [1.2, 0.8], yaw_rad: 0.3}
    - {center: [10.0, 2.0], size: [0.8, 0.8]}
  circles:
    - {center: [4.5, -2.2], radius_m: 0.25}
    - {center: [8.0, 2.4], radius_m: 0.2}
    - {center: [11.5, -2.0], radius_m: 0.3}
pedestrians: []
