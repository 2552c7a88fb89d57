name: static
description: >
  Static obstacles only: a 6 m wide hall with a block on the straight line from start to goal, a
  box and a pillar beside it. The route detours around the block with about 0.55 m of clearance.
timeout_s: 40
robot:
  start: [0.0, 0.0, 0.0]      # x m, y m, yaw rad
  goal: [10.0, 0.0]
  goal_tolerance_m: 0.25
route: [[2.5, 0.0], [3.5, -1.3], [4.5, -1.3], [5.5, 0.0]]
world:
  bounds: [-2.0, -4.0, 13.0, 4.0]   # xmin ymin xmax ymax of the static map, m
  walls:
    - {from: [-1.5, -3.0], to: [12.5, -3.0]}
    - {from: [-1.5, 3.0], to: [12.5, 3.0]}
    - {from: [-1.5, -3.0], to: [-1.5, 3.0]}
    - {from: [12.5, -3.0], to: [12.5, 3.0]}
  boxes:
    - {center: [4.0, {uniform: [-0.1, 0.1]}], size: [1.0, 1.0]}
    - {center: [7.5, {uniform: [1.15, 1.35]}], size: [1.0, 1.0], yaw_rad: {uniform: [-0.2, 0.2]}}
  circles:
    - {center: [8.8, {uniform: [-1.1, -0.9]}], radius_m: 0.25}
pedestrians: []
