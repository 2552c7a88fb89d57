# dompi parameters, one section per service. Units are in the key names or comments.
# Override any key with an environment variable DOMPI__<SECTION>__<KEY>=value, e.g.
#   DOMPI__ZENOH__MODE=peer. DOMPI_ROBOT and DOMPI_ROUTER override robot and zenoh.router.

robot:
  id: r1                          # key chunk: dompi/<robot>/<topic> (DOMPI_ROBOT overrides)
  footprint: {length_m: 0.60, width_m: 0.50}   # the body the planner, safety layer, viz and benches use

zenoh:
  mode: client                 # client (through a router) or peer
  router: tcp/127.0.0.1:7447   # the router's endpoint, for both modes
  listen: []                   # extra endpoints a peer listens on
  connect_retry_s: 1.0         # wait between attempts while the router is unreachable
  connect_timeout_s: 1.0       # give up one attempt after this long
  wait_before_drop_ms: 20.0    # a publish waits this long for a full link queue, then drops (Zenoh: 1)
  router_config: config/zenoh-router.json5
  certs: ""                    # a `dompi certs` directory: mutual TLS to a tls/ router (DOMPI_CERTS)
  identity: ""                 # the certificate to show; "" = <service>.<robot>, viz, or operator

node:
  queue_depth: 16              # per-subscription samples kept; the oldest is dropped beyond
  log_throttle_s: 5.0          # one repeated warning per this many seconds per cause
  express: true                # publish without batching: lower latency
  close_timeout_s: 1.0         # longest wait for the zenoh session to close on shutdown

sim:
  control_dt_s: 0.05              # lockstep control period
  counterfactual_horizon_s: 10.0  # how long the no-pedestrian branch runs looking for a response
  robot:                          # the simulated chassis
    length_m: 0.60
    width_m: 0.50
    max_speed_mps: 1.0
    min_speed_mps: -0.5
    max_yaw_rate_rps: 1.5
    max_accel_mps2: 1.5
    max_yaw_accel_rps2: 3.0
    lag_s: 0.10                   # first-order actuator time constant
  lidar:                          # RPLIDAR A2 as we run it
    beams: 800
    rate_hz: 10.0
    range_min_m: 0.15
    range_max_m: 12.0
    noise_fraction: 0.01          # range noise σ as a fraction of the range
    dropout_probability: 0.01
    mount_x_m: 0.0
    mount_y_m: 0.0
    mount_yaw_rad: 0.0
  service:                        # python -m sim: the world on the wall clock (dompi up --sim)
    scenario: crossing_walk       # a name in sim/scenarios/ or a YAML path
    seed: 0                       # the batch seed and the run: which episode of the scenario,
    run: 0                        # the same one the lockstep bench draws for them
    step_hz: 100.0
    truth_hz: 20.0
    chassis: tcp:127.0.0.1:5760   # the simulated chassis' SLCAN adapter (tcp:HOST:PORT or pty:PATH)
    lidar: tcp:127.0.0.1:5761     # the RPLIDAR emulator (tcp:HOST:PORT or pty:PATH)
    hold_until_goal: true         # people wait for the first goal
    bridge_state_file: ""         # the bridge's odometry checkpoint, removed as a new world starts

planner:
  critics: [constraint, goal, goal_angle, path_align, path_follow, path_angle, prefer_forward,
            obstacles, dynamic_obstacles]   # which score, in this order (services/planner/mppi/critics/)
  limits:                         # one set for DO-MPPI, MPPI, DWA and MPC (§2.3; chassis accels)
    v_min_mps: -0.1
    v_max_mps: 0.8
    evading_v_min_mps: -0.1       # while every sample meets someone, back off up to this fast
    w_max_rps: 1.0
    accel_mps2: 1.5
    yaw_accel_rps2: 3.0
  optimizer:                      # Table 1 of the paper, then Nav2 MPPI's defaults
    samples: 2000                 # K
    steps: 30                     # T
    model_dt_s: 0.05              # Δt
    temperature: 0.1              # λ
    gamma: 0.005                  # control cost; Nav2's γ/λ (0.015/0.3) at λ = 0.1
    v_std_mps: 0.2
    w_std_rps: 0.4
    collision_cost: 100000.0      # C_collision
    escape_samples: false         # beyond the paper: stopping, backing off and side-steps among the samples
  path_align: {enabled: true, weight: 3.0, offset_from_furthest: 20, trajectory_point_step: 4}
  path_follow: {enabled: true, weight: 5.0, offset_from_furthest: 6}
  path_angle: {enabled: true, weight: 4.0, offset_from_furthest: 4, max_angle_to_furthest_rad: 0.785}
  prefer_forward: {enabled: true, weight: 7.0}
  goal: {enabled: true, weight: 5.0, threshold_to_consider_m: 1.0}
  goal_angle: {enabled: true, weight: 3.0, threshold_to_consider_m: 1.0}
  obstacles:                      # static safety from the costmap
    enabled: true
    critical_weight: 20.0
    repulsion_weight: 1.5
    collision_margin_m: 0.10
    inflation_radius_m: 0.55
  constraint: {enabled: true, weight: 4.0}
  dynamic_obstacles:              # the paper's DynamicObstaclesCritic
    enabled: true
    weight: 10.0                  # w_dyn
    padding_m: 0.10               # δ_padding: R_safe = r + δ
    max_obstacles: 16
    max_range_m: 8.0
    confirmed_only: true
    covariance_growth: false      # extension: R grows with the track's covariance
    covariance_sigmas: 2.0
    max_growth_m: 0.5
    safety_band_m: 0.0            # extension: soft cost within this band beyond R (0 = off)
    soft_weight: 20.0
    collision_until_end: false    # beyond the paper: a contact costs the steps left, not the steps inside
    contact_speed_steps: 0.0      # ... and this many steps more per m/s of closing speed at contact
    depth_steps: 0.0              # ... and per 0.1 m of the deepest reach into a person's zone
    speed_scaled: false           # beyond the paper: growth over the rollout's stopping time only,
    reaction_s: 0.3               #   reaction_s + v / stop_decel_mps2; the band shrinks with speed
    stop_decel_mps2: 1.5
    band_full_speed_mps: 0.8      #   to band_min_fraction of itself at rest
    band_min_fraction: 0.1
    standing_speed_mps: 0.2       #   a slower track stands: standing_padding_m, no velocity growth
    standing_padding_m: 0.05
  costmap:
    size_m: 8.0                   # rolling window, 160 × 160 cells at 0.05 m
    resolution_m: 0.05
    use_static_map: true
    inf_is_valid: true
    raytrace_range_m: 5.0
    clear_moving_tracks: true     # do_mppi: people walking are the dynamic critic's
    moving_speed_mps: 0.2
    track_clear_margin_m: 0.15
  path: {window_points: 100, spacing_m: 0.05}
  replan:                         # the reference path again, on the local costmap, when structure
    enabled: true                 # the map did not show (or no map at all) blocks it (replan.py)
    lookahead_m: 3.0              # the path this far ahead must clear the inscribed radius + margin
    min_interval_s: 1.0           # at most one search a second
    target_margin_m: 0.1          # it rejoins the old path where that clears by this much more,
    target_past_m: 1.0            #   this far past the blockage: behind a box's near face is box
    stall_s: 10.0                 # not this much closer to the goal for this long: status "blocked:"
    progress_m: 0.3
    given_paths: false            # also replan a path the caller gave (the lockstep bench's route)
    memory_s: 15.0                # structure out of sight (a box's far face) kept this long for it,
    memory_min_marked_s: 1.0      # once the costmap had it marked this long on end (people pass)
    person_margin_m: 0.3          # cells this close to a tracked person's circle are not structure
  resume:                         # beyond the paper (resume.py): someone who stopped may walk on
    enabled: false
    memory_s: 5.0                 # a stop this long after walking is still a pause
    walking_speed_mps: 0.4        # faster: their velocity is remembered
    standing_speed_mps: 0.2       # slower: standing, and predicted walking on as well
  followers:                      # beyond the paper (followers.py): someone keeping pace behind
    enabled: false
    range_m: 3.0                  # behind the robot, this near,
    walking_speed_mps: 0.2        # both walking its way at least this fast,
    speed_margin_mps: 0.15        # within this of the robot's speed (the gap held),
    slowed_mps: 0.25              # having slowed this much to keep it, from the fastest
    memory_s: 5.0                 # they walked this recently,
    hold_s: 1.0                   # for this long: a follower, not in the dynamic critic
    release_closing_mps: 0.6      # closing faster than this: no longer one
  lane:                           # beyond the paper (lane.py): which side of people the path runs
    enabled: false
    lookahead_m: 6.0
    max_offset_m: 4.0
    step_m: 0.1                   # up to fine_within_m, then twice as coarse
    fine_within_m: 2.0
    max_slope: 1.0                # sideways m per m along the path
    steep_slope: 3.0              # tried where no side is free at max_slope (a group too near),
    steep_speed_mps: 0.8          # at plan_speed_mps, then at this speed
    plan_speed_mps: 0.6           # the robot is at each point of the path then,
    time_window_s: 1.0            # give or take this
    paces_mps: [0.8, 0.6, 0.45, 0.3]   # top speeds tried on the chosen side; the slowest if none is free
    moving_speed_mps: 0.2
    moving_clearance_m: 0.5       # body edge to a walking person's edge
    standing_clearance_m: 0.15
    static_clearance_m: 0.10
    travel_cost: 0.5              # per m the robot must move sideways to a side
    switch_cost: 0.3              # per m the chosen side moves from last cycle's
    turn_rate_rps: 1.0            # a side's travel counts turning to face it at this rate (the
                                  # robot's w_max), as plan_speed_mps × the turn's time; 0: not
    turn_deg: [45.0, 90.0]        # for the pace: someone walking towards the robot may turn this far
    turn_starts_s: [0.0, 1.0, 2.0, 3.0]   # towards the path, now or this many seconds from now
    follow_deg: 30.0              # someone walking down the path towards the robot, this near
    follow_lateral_m: 1.0         # head on and this near it, may follow it round its bends
    wait_for_crossers: false      # someone crossing met even at the slowest pace: pace 0, wait
    refuge_horizon_s: 4.0         # not yet on its side, and standing still would be met by someone
                                  # walking within this long: the fastest pace (waiting is no
                                  # refuge); 0: never
  dwa:                            # baseline, tuned on `static`, then frozen
    window_s: 0.25                # the dynamic window: what the accelerations reach in this time
    v_samples: 11
    w_samples: 21
    sim_time_s: 1.5               # the MPPI horizon
    sim_dt_s: 0.1
    lookahead_m: 1.5
    obstacle_range_m: 3.0
    safety_margin_m: 0.05
    obstacle_weight: 0.5
    path_weight: 2.0
    goal_weight: 3.0
    heading_weight: 0.8
    speed_weight: 1.0
  mpc:                            # baseline (CasADi + IPOPT), tuned on `static`, then frozen
    steps: 15                     # N × dt_s = 1.5 s, the MPPI horizon
    dt_s: 0.1
    solve_every_s: 0.1
    track_weight: 1.0
    heading_weight: 0.5
    du_weight: 0.5
    slack_weight: 1000.0          # soft obstacle constraints
    margin_m: 0.05
    obstacle_slots: 12
    obstacle_range_m: 3.0
    return_spacing_m: 0.25
    max_iterations: 60
    max_failures: 5               # then stop
  service:
    variant: do_mppi_yield        # what the service runs: the paper's sections above plus the
                                  # extensions measured on the encounter suite (2.5 s horizon,
                                  # K = 1200, soft band, covariance radius, contacts costed from
                                  # first touch, speed-scaled zones, escapes, lane and pace;
                                  # services/planner/variants.py); do_mppi is the paper's form,
                                  # mppi has no dynamic critic
    rate_hz: 20.0                 # cmd_vel rate
    slow_cycle_ms: 50.0           # a cycle over this is logged with its stages and counted
    plan_on_perception: true      # plan at once on fresh tracks; the timer keeps the rest
    numba_threads: 1              # per parallel kernel; 0 = every core. Beside the other services
                                  # one thread is steadier: a parallel region waits for its slowest thread
    odom_timeout_s: 0.2           # older inputs mean a zero command and the reason
    tracks_timeout_s: 0.5
    scan_timeout_s: 0.5
    published_samples: 8
    hold_without: []                # drive only while these services are alive, e.g. [viz]; [] = carry on

tracker:
  segmentation:
    gap_base_m: 0.10              # breakpoint when neighbours are farther than base + factor × range
    gap_range_factor: 0.03
    min_points: 3
    max_missing: 1                # dropped beams tolerated inside a segment: one; two in a row is a
                                  # gap (two people abreast 9 m out, 0.19 m apart, leave two empty);
                                  # a person split by two dropouts is rejoined (duplicate_distance_m)
    max_range_m: 10.0
  static_rejection:
    map_margin_m: 0.15            # returns this close to the static map are the map
    max_extent_m: 1.2             # longer segments are walls
    line_residual_m: 0.015        # long and this straight: a wall
    line_min_length_m: 0.5
    face_min_length_m: 0.7        # longer than anyone is across, and straight within
    face_residual_per_m: 0.01     # line_residual_m + this × range: a face (range noise σ 1 %)
  static_evidence:                # without a map: was the space seen free a moment ago? (free_space.py)
    enabled: true
    window_s: 4.0                 # scans remembered (see free_space.py)
    min_scans: 5                  # no judgement before this many scans spanning this long (what
    min_span_s: 1.2               # stood there from the start was never seen elsewhere)
    min_observations: 6           # point-scan looks before a detection may be called static
    max_free_fraction: 0.35       # static: at most this share of them saw through it
    tolerance_m: 0.08             # a return within this + fraction × distance of a point is a hit
    tolerance_fraction: 0.02
    free_angle_deg: 0.9           # seen free only when every beam this near it passes it too
    timing_error_s: 0.02          # and, turning, this × both scans' turn rates more (the odometry's
                                  # clock against the scan's: free_space.py)
    max_range_m: 10.0
  circle:
    min_radius_m: 0.10
    max_radius_m: 0.60
    prior_radius_m: 0.30
    min_arc_points: 6
    prior_line_max_ratio: 0.5     # prior circle behind the points' line when they lie on one
  filter:                         # constant-velocity Kalman filter (filterpy)
    accel_std_mps2: 1.0           # white-noise acceleration
    measurement_std_m: 0.04
    occluded_std_m: 0.3           # extra R while part of the body is hidden
    initial_velocity_std_mps: 1.5
    gate_chi2: 13.8               # 99.9 % for 2 dof
    max_gate_m: 1.2
    unfitted_std_m: 0.05          # extra R when the prior radius placed the centre
    manoeuvre_gate_m: 0.5         # a confirmed track no detection met in its gate takes an unclaimed
                                  # one this near (someone stopped or turned sharply), its velocity
    manoeuvre_velocity_std_mps: 0.7  # variance raised by this squared first: the new course in a scan
    manoeuvre_back_m: 0.15        # but none farther back than this behind its last measured centre
    max_speed_mps: 2.5            # nobody walks faster: a detection farther from a track's last
    jump_slack_m: 0.35            # measured centre than this speed allows, and this slack, is not it
  lifecycle:
    confirm_hits: 3               # M of
    confirm_window: 5             # N scans
    max_coast_s: 1.0
    hidden_coast_s: 2.0           # a confirmed track the scan cannot see (something nearer on most of
    hidden_margin_m: 0.1          # its beams, by this) coasts this long: the one behind in a file
    moving_speed_mps: 0.15
    duplicate_distance_m: 0.35
    motion_window_s: 1.0          # a velocity is reported only once the measured centres of the
    motion_min_points: 3          # last window (this many at least) moved along a line fit by
    motion_min_travel_m: 0.1      # this much, or 3 cm per metre of range if more (range noise
    motion_travel_per_m: 0.03     # grows), over twice their scatter about it, in the filter
    motion_min_agreement: 0.7     # velocity's direction (cos): jitter and sliding fits stand still
    motion_scatter_factor: 2.0
    radius_smoothing: 0.2         # weight of a new radius in the track's running mean
    initial_radius_var_m2: 0.01
  service:
    max_extrapolation_s: 0.02     # a scan waits for the odometry to reach its stamp; when the next
                                  # scan comes first, this much guessing ahead at most, or dropped

base_bridge:
  can:
    interface: socketcan          # env CAN_INTERFACE overrides; slcan in the sim
    channel: can0                 # env CAN_CHANNEL overrides; socket://127.0.0.1:PORT or a pty path
    bitrate: 500000
    slcan_sleep_after_open_s: 0.0
    reopen_s: 1.0
    dbc: firmware/can/chassis.dbc
  limits:                         # what the bridge will ever command (the chassis clamps again)
    v_min_mps: -0.5
    v_max_mps: 1.0
    w_max_rps: 1.5
  command_rate_hz: 50.0           # motion command every 20 ms (AgileX protocol V2)
  cmd_timeout_s: 0.25             # cmd_vel older than this => zero velocity
  feedback_timeout_s: 0.2         # no chassis frame this long => link "silent"
  state_rate_hz: 10.0
  mode_retry_s: 0.5
  track_width_m: 0.55             # effective skid-steer track, as in firmware/core/params.c
  max_odom_step_m: 0.5
  imu_timeout_s: 0.1
  cmd_source: planner             # the moment its liveliness token vanishes, command zero
  state_file: ""                  # odometry checkpoint so a restarted bridge keeps the odom frame
  state_max_age_s: 3600.0

safety:                           # the layer between the planner and CAN (dompi/safety), run by the
                                  # base bridge on every command and every scan, and by the lockstep bench
  enabled: true                   # false only to reproduce the paper's bench without it
  brake_decel_mps2: 3.0           # fields are sized with this; the firmware's quick-stop ramp is 6 m/s²
                                  # (firmware/core/params.c): half of it for floors, load and motor lag
  brake_yaw_decel_rps2: 6.0
  actuator_delay_s: 0.10          # command on CAN until the wheels follow (motor lag, CAN, firmware tick)
  command_period_s: 0.02          # one base_bridge command period: the next check comes this much later
  margin_m: 0.10                  # kept between the body and any return once stopped
  scan_timeout_s: 0.3             # no valid scan newer than this => timeout_action
  timeout_action: stop            # stop, or creep at creep_speed_mps
  creep_speed_mps: 0.1
  min_valid_fraction: 0.05        # a scan with fewer valid beams is bad (a blinded or broken lidar)
  moving_speed_mps: 0.05          # below this the present motion counts as rest
  warning: {enabled: true, time_s: 1.0, speed_mps: 0.4}   # a return within 1 s at the requested speed caps |v|
  tracks:                         # people from the tracker, predicted over the stopping time
    enabled: true
    confirmed_only: false         # tentative tracks count too: a person stepping out, before confirmation
    padding_m: 0.05
    max_age_s: 0.5
    max_speed_mps: 3.0
    sigmas: 2.0                   # a track's circle grows by 2 σ of its position, and of its velocity × t
    max_growth_mps: 1.5           # ... that velocity term at most a brisk walk
    max_position_growth_m: 0.3
    margin_full_speed_mps: 0.5    # the margin to a person grows to margin_m by this speed
    escape_horizon_s: 1.5         # walking into the robot even if it stops: moving away that
                                  # puts the contact off within this passes (else stop),
    escape_room_m: 0.05           # or that, kept up, leaves this much more room than standing
    walking_speed_mps: 0.2        # someone faster who would walk into the robot standing still
                                  # is not a wall to the present-motion stop: stopping is no refuge

lidar:                            # the RPLIDAR A2 service (services/lidar)
  port: /dev/ttyUSB0              # any pyserial URL; env LIDAR_PORT overrides (a pty, socket://...)
  baudrate: 115200                # A2M8 (the A2M12 runs at 256000)
  scan_mode: auto                 # express when the firmware has it (>= 1.17), else standard
  motor_pwm: 660                  # Slamtec's default duty, through the accessory board
  frame_id: base_link             # scans are published in the robot frame
  mount_x_m: 0.0                  # the lidar's position and 0° direction on the robot
  mount_y_m: 0.0
  mount_yaw_rad: 0.0
  beams: 0                        # 0: one beam per sample of a revolution (800 express, 200 standard)
  range_min_m: 0.15
  range_max_m: 12.0
  timeout_s: 1.0                  # a request's answer
  data_timeout_s: 1.0             # no scan bytes for this long => reconnect
  retry_s: 1.0
  health_retries: 3

viz:                              # python -m services.viz (dompi up --rerun / --rerun-spawn)
  scan_every: 1
  plan_every: 2
