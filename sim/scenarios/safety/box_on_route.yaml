name: box_on_route
description: >
  A box stands on the straight route, which does not know it (no detour); there is room to pass
  on either side. A robot that follows the route blindly drives into it.
timeout_s: 40
robot:
  start: [0.0, 0.0, 0.0]
  goal: [10.0, 0.0]
  goal_tolerance_m: 0.25
world:
  bounds: [-2.0, -4.0, 13.0, 4.0]
  walls:
    - {from: [-1.5, -3.5], to: [12.5, -3.5]}
    - {from: [-1.5, 3.5], to: [12.5, 3.5]}
  boxes:
    - {center: [5.0, {uniform: [-0.3, 0.3]}], size: [0.8, 1.0]}
