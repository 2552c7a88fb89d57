# dompi parameters, one section per service. Units are in the key names or comments.
# Override any key with an environment variable DOMPI__<SECTION>__<KEY>=value, e.g.
#   DOMPI__ZENOH__MODE=peer. DOMPI_ROBOT and DOMPI_ROUTER override robot and zenoh.router.

robot: r1                      # key chunk: dompi/<robot>/<topic>

zenoh:
  mode: client                 # client (through a router) or peer
  router: tcp/127.0.0.1:7447   # the router's endpoint, for both modes
  listen: []                   # extra endpoints a peer listens on
  connect_retry_s: 1.0         # wait between attempts while the router is unreachable
  connect_timeout_s: 1.0       # give up one attempt after this long
  router_config: config/zenoh-router.json5

node:
  queue_depth: 16              # per-subscription samples kept; the oldest is dropped beyond
  log_throttle_s: 5.0          # one repeated warning per this many seconds per cause
  express: true                # publish without batching: lower latency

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
