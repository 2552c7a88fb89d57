# The process graph, written once (dompi/stack.py reads it).
#
# `dompi up` starts these processes from it, the router's access rules (dompi/access.py) give each
# service what it puts, subscribes to and watches here and nothing more, and
# tests/dompi/test_stack_description.py checks docker-compose.yml, the README's tables and the
# import contracts against it. Topics are relative to dompi/<robot>/.
#
# profiles: sim (the simulator stands in for the devices) and hardware (the robot's own); a service
#   with none runs only when asked for (viz: `dompi up --rerun` / `--rerun-spawn`).
# env: what the launcher sets for a profile. {chassis_port} and {lidar_port} are the simulated
#   devices' loopback ports (dompi up: free ones; compose: 5760 and 5761); {state_dir} is where the
#   bridge keeps its odometry checkpoint (dompi up: the run directory; compose: a volume).
# devices: the variables that name a device on the robot; their default is the service's own
#   parameter in params.yaml. `dompi up --hardware` passes yours through; compose takes them from
#   its own variables of the same name (`LIDAR_PORT=/dev/ttyUSB1 docker-compose ...`).

services:
  sim:
    module: sim
    profiles: [sim]
    puts: [sim/truth]
    subscribes: [goal]
    env:
      sim:
        DOMPI__SIM__SERVICE__CHASSIS: "tcp:127.0.0.1:{chassis_port}"
        DOMPI__SIM__SERVICE__LIDAR: "tcp:127.0.0.1:{lidar_port}"
        # a new world starts the robot at the scenario's start: the last run's checkpoint is wrong
        DOMPI__SIM__SERVICE__BRIDGE_STATE_FILE: "{state_dir}/odom.json"

  lidar:
    module: services.lidar
    profiles: [sim, hardware]
    puts: [scan]
    env:
      sim:
        LIDAR_PORT: "socket://127.0.0.1:{lidar_port}"
    devices:
      LIDAR_PORT: lidar.port

  tracker:
    module: services.tracker
    profiles: [sim, hardware]
    puts: [tracks]
    subscribes: [scan, odom]

  planner:
    module: services.planner
    profiles: [sim, hardware]
    puts: [cmd_vel, plan, local_plan]
    subscribes: [odom, scan, tracks, goal]
    watches: ["*"]                # planner.service.hold_without may name any service

  base_bridge:
    module: services.base_bridge
    profiles: [sim, hardware]
    puts: [odom, base/state, safety]
    subscribes: [cmd_vel, scan, tracks]
    watches: [planner]            # cmd_vel only while its source's token is alive
    env:
      sim:
        CAN_INTERFACE: slcan
        CAN_CHANNEL: "socket://127.0.0.1:{chassis_port}"
        DOMPI__BASE_BRIDGE__STATE_FILE: "{state_dir}/odom.json"
      hardware:
        DOMPI__BASE_BRIDGE__STATE_FILE: "{state_dir}/odom.json"
    devices:
      CAN_INTERFACE: base_bridge.can.interface
      CAN_CHANNEL: base_bridge.can.channel

  viz:
    module: services.viz
    profiles: []
    subscribes: ["**"]
    site_wide: true

# Commands stop first: the planner before what feeds it, the bridge (which then sends zero) and
# the simulated chassis last.
stop_order: [planner, tracker, lidar, viz, base_bridge, sim]
