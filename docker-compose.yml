# dompi on one machine: `docker compose --profile sim up` (the simulator stands in for the
# devices) or `docker compose --profile hardware up` (the RPLIDAR on /dev/ttyUSB0, the chassis on
# SocketCAN can0). Every container uses the host network, so the router's loopback endpoint in
# config/zenoh-router.json5 is everyone's, and SocketCAN is reachable. Send a goal with
# `docker compose exec planner dompi goal 10 0`.
#
# The secure profile (mutual TLS, the router's access control): make the certificates and the
# router's config, then start with config/secure.env (README, "Running across machines"):
#   dompi certs --dir certs --robot r1 --host <the robot's address>
#   dompi router --certs certs --robot r1 --listen 'tls/[::]:7447' --peer router.operator \
#       --certs-at /etc/dompi/certs --write-config certs/router.json5
#   docker-compose --env-file config/secure.env --profile hardware up -d

x-python-service: &python-service
  build:
    context: .
    network: host                        # the wheels scripts/compose-up serves on loopback
    args:
      BASE: ${DOMPI_BASE_IMAGE:-python:3.11-slim-bookworm}   # scripts/compose-up: dompi-base:bookworm offline
      WHEELS: ${DOMPI_WHEELS:-}          # scripts/compose-up offline: http://127.0.0.1:<port>
      WHEELS_STAMP: ${DOMPI_WHEELS_STAMP:-}
  image: dompi:latest
  network_mode: host
  restart: always                        # a crash or a `docker kill`: started again
  stop_grace_period: 10s                 # SIGTERM reaches the service (PID 1): the bridge sends zero
  depends_on: [router]
  environment: &python-env
    DOMPI_ROUTER: ${DOMPI_ROUTER:-tcp/127.0.0.1:7447}
    DOMPI_ROBOT: ${DOMPI_ROBOT:-r1}
    DOMPI_CERTS: ${DOMPI_CERTS:-}          # /etc/dompi/certs with config/secure.env
  volumes: &certs
    - ${DOMPI_CERTS_DIR:-./certs}:/etc/dompi/certs:ro

x-health: &health
  interval: 5s
  timeout: 10s                           # a Python probe (~0.5 s of CPU) in a busy container
  retries: 3
  start_period: 20s

services:
  router:
    # eclipse/zenoh at the same 1.10.x as the eclipse-zenoh Python package; where no registry is
    # reachable DOMPI_ROUTER_IMAGE=dompi:latest, whose entrypoint runs `dompi router -c FILE`
    image: ${DOMPI_ROUTER_IMAGE:-eclipse/zenoh:1.10.2}
    network_mode: host
    restart: always
    command: ["-c", "/etc/zenoh/router.json5"]
    volumes:
      - ${DOMPI_ROUTER_CONFIG:-./config/zenoh-router.json5}:/etc/zenoh/router.json5:ro
      - ${DOMPI_CERTS_DIR:-./certs}:/etc/dompi/certs:ro

  tracker:
    <<: *python-service
    command: ["python", "-m", "services.tracker"]
    healthcheck:
      <<: *health
      test: ["CMD", "dompi", "health", "tracker", "--quiet"]

  planner:
    <<: *python-service
    command: ["python", "-m", "services.planner"]
    healthcheck:
      <<: *health
      test: ["CMD", "dompi", "health", "planner", "--quiet"]

  # ---- simulation: the sim serves the emulated RPLIDAR and the simulated chassis on loopback

  sim:
    <<: *python-service
    profiles: [sim]
    command: ["python", "-m", "sim"]
    environment:
      <<: *python-env
      DOMPI__SIM__SERVICE__SCENARIO: ${DOMPI_SCENARIO:-crossing_walk}
      DOMPI__SIM__SERVICE__CHASSIS: tcp:127.0.0.1:5760
      DOMPI__SIM__SERVICE__LIDAR: tcp:127.0.0.1:5761
      # a new world starts the robot at the scenario's start: the last run's checkpoint is wrong
      DOMPI__SIM__SERVICE__BRIDGE_STATE_FILE: /var/lib/dompi/odom.json
    volumes:
      - dompi-state:/var/lib/dompi
    healthcheck:
      <<: *health
      test: ["CMD", "dompi", "health", "sim", "--quiet"]

  lidar:
    <<: *python-service
    profiles: [sim]
    command: ["python", "-m", "services.lidar"]
    depends_on: [router, sim]
    environment:
      <<: *python-env
      LIDAR_PORT: socket://127.0.0.1:5761
    healthcheck:
      <<: *health
      test: ["CMD", "dompi", "health", "lidar", "--quiet"]

  base_bridge:
    <<: *python-service
    profiles: [sim]
    command: ["python", "-m", "services.base_bridge"]
    depends_on:                          # after the sim has cleared the last run's checkpoint
      router: {condition: service_started}
      sim: {condition: service_healthy}
    environment:
      <<: *python-env
      CAN_INTERFACE: slcan
      CAN_CHANNEL: socket://127.0.0.1:5760
      DOMPI__BASE_BRIDGE__STATE_FILE: /var/lib/dompi/odom.json
    volumes:
      - dompi-state:/var/lib/dompi
      - ${DOMPI_CERTS_DIR:-./certs}:/etc/dompi/certs:ro
    healthcheck:
      <<: *health
      test: ["CMD", "dompi", "health", "base_bridge", "--quiet"]

  # ---- hardware: the RPLIDAR A2 on its USB serial adapter, the chassis on SocketCAN

  lidar-hw:
    <<: *python-service
    profiles: [hardware]
    command: ["python", "-m", "services.lidar"]
    # /dev itself, not the one device: a lidar plugged in late (or again) is found, and a robot
    # without it starts and says "waiting for the RPLIDAR" instead of refusing to create the
    # container; the cgroup rule lets it open USB serial adapters (ttyUSB 188, ttyACM 166) only
    volumes:
      - /dev:/dev
      - ${DOMPI_CERTS_DIR:-./certs}:/etc/dompi/certs:ro
    device_cgroup_rules: ["c 188:* rmw", "c 166:* rmw"]
    environment:
      <<: *python-env
      LIDAR_PORT: ${LIDAR_PORT:-/dev/ttyUSB0}
    healthcheck:
      <<: *health
      test: ["CMD", "dompi", "health", "lidar", "--quiet"]

  base_bridge-hw:
    <<: *python-service
    profiles: [hardware]
    command: ["python", "-m", "services.base_bridge"]
    environment:
      <<: *python-env
      CAN_INTERFACE: ${CAN_INTERFACE:-socketcan}
      CAN_CHANNEL: ${CAN_CHANNEL:-can0}
      DOMPI__BASE_BRIDGE__STATE_FILE: /var/lib/dompi/odom.json
    volumes:
      - dompi-state:/var/lib/dompi
      - ${DOMPI_CERTS_DIR:-./certs}:/etc/dompi/certs:ro
    healthcheck:
      <<: *health
      test: ["CMD", "dompi", "health", "base_bridge", "--quiet"]

volumes:
  dompi-state:
