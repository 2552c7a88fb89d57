name: ten_movers
description: Ten people crossing in front of the robot at once, for the tracker's
  worst case.
timeout_s: 12
robot:
  start:
  - 0.0
  - 0.0
  - 0.0
  goal:
  - 0.0
  - 0.0
world:
  bounds:
  - -2.0
  - -6.0
  - 12.0
  - 6.0
pedestrians:
- start:
  - 2.0
  - -4.0
  heading_rad: 1.5707963267948966
  distance_m: 8.0
  speed_mps:
    uniform:
    - 0.6
    - 1.4
  start_delay_s:
    uniform:
    - 0.0
    - 2.0
- start:
  - 2.8
  - 4.0
  heading_rad: -1.5707963267948966
  distance_m: 8.0
  speed_mps:
    uniform:
    - 0.6
    - 1.4
  start_delay_s:
    uniform:
    - 0.0
    - 2.0
- start:
  - 3.6
  - -4.0
  heading_rad: 1.5707963267948966
  distance_m: 8.0
  speed_mps:
    uniform:
    - 0.6
    - 1.4
  start_delay_s:
    uniform:
    - 0.0
    - 2.0
- start:
  - 4.4
  - 4.0
  heading_rad: -1.5707963267948966
  distance_m: 8.0
  speed_mps:
    uniform:
    - 0.6
    - 1.4
  start_delay_s:
    uniform:
    - 0.0
    - 2.0
- start:
  - 5.2
  - -4.0
  heading_rad: 1.5707963267948966
  distance_m: 8.0
  speed_mps:
    uniform:
    - 0.6
    - 1.4
  start_delay_s:
    uniform:
    - 0.0
    - 2.0
- start:
  - 6.0
  - 4.0
  heading_rad: -1.5707963267948966
  distance_m: 8.0
  speed_mps:
    uniform:
    - 0.6
    - 1.4
  start_delay_s:
    uniform:
    - 0.0
    - 2.0
- start:
  - 6.800000000000001
  - -4.0
  heading_rad: 1.5707963267948966
  distance_m: 8.0
  speed_mps:
    uniform:
    - 0.6
    - 1.4
  start_delay_s:
    uniform:
    - 0.0
    - 2.0
- start:
  - 7.6000000000000005
  - 4.0
  heading_rad: -1.5707963267948966
  distance_m: 8.0
  speed_mps:
    uniform:
    - 0.6
    - 1.4
  start_delay_s:
    uniform:
    - 0.0
    - 2.0
- start:
  - 8.4
  - -4.0
  heading_rad: 1.5707963267948966
  distance_m: 8.0
  speed_mps:
    uniform:
    - 0.6
    - 1.4
  start_delay_s:
    uniform:
    - 0.0
    - 2.0
- start:
  - 9.2
  - 4.0
  heading_rad: -1.5707963267948966
  distance_m: 8.0
  speed_mps:
    uniform:
    - 0.6
    - 1.4
  start_delay_s:
    uniform:
    - 0.0
    - 2.0
