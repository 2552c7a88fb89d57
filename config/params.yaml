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
