"""`docker compose up` for real: scripts/compose-up builds the images (here without a registry:
a base from Debian's packages, the Python packages from a wheelhouse made on this host, the
router our own image running `dompi router`), starts the sim profile, every healthcheck goes
green, a goal sent with `docker-compose exec planner dompi goal 10 0` is reached (judged from
sim/truth, read from the host over the router), a `docker kill`ed planner leaves the wheels at
rest within 0.5 s and docker starts it again, and `docker-compose down` leaves nothing behind.
Then the hardware profile with no devices: the router and the planner up, the missing lidar and
CAN said in one line each, retried without a hot crash loop.

Needs root (dockerd). CI runs as root: there a missing root is a failure, elsewhere a skip."""

from __future__ import annotations

import json
import math
import os
import subprocess
import time
from pathlib import Path

import pytest

from dompi.config import load
from dompi.msgs import SimTruth
from dompi.node import Node

ROOT = Path(__file__).resolve().parents[2]
COMPOSE = ["docker-compose", "-f", str(ROOT / "docker-compose.yml")]
SERVICES_SIM = ("router", "sim", "lidar", "tracker", "planner", "base_bridge")
# no registry here: the base from Debian's packages and our own router image (scripts/compose-up)
ENV = dict(os.environ, DOMPI_OFFLINE="1", COMPOSE_PROJECT_NAME="dompi", DOMPI_ROUTER_IMAGE="dompi:latest",
           DOMPI_BASE_IMAGE="dompi-base:bookworm")

pytestmark = pytest.mark.timeout(2400)


def _need_root():
    if os.geteuid() != 0:
        reason = "the compose test runs dockerd: it needs root (CI runs as root)"
        if os.environ.get("CI"):
            pytest.fail(reason)
        pytest.skip(reason)


def _run(*argv, timeout=600, check=True) -> subprocess.CompletedProcess:
    r = subprocess.run(list(argv), capture_output=True, text=True, timeout=timeout, env=ENV, cwd=ROOT)
    if check and r.returncode != 0:
        raise AssertionError(f"{' '.join(argv)} exited {r.returncode}:\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}")
    return r


def _container(service: str) -> str:
    return _run(*COMPOSE, "ps", "-q", service).stdout.strip()


def _health(service: str) -> str:
    cid = _container(service)
    if not cid:
        return "absent"
    state = json.loads(_run("docker", "inspect", cid).stdout)[0]["State"]
    return (state.get("Health") or {}).get("Status", state["Status"])


def _rfc3339(text: str) -> float:
    """Docker's timestamps (nanoseconds, Z) as epoch seconds."""
    import datetime as dt
    head, _, frac = text.rstrip("Z").partition(".")
    base = dt.datetime.strptime(head, "%Y-%m-%dT%H:%M:%S").replace(tzinfo=dt.timezone.utc).timestamp()
    return base + (float("0." + frac) if frac else 0.0)


def _wait(pred, timeout: float, what: str, poll: float = 0.5):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if pred():
            return
        time.sleep(poll)
    raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")


@pytest.fixture(scope="module")
def built():
    _need_root()
    t0 = time.monotonic()
    _run("bash", "scripts/compose-up", "--build-only", timeout=2400)
    print(f"compose-up --build-only: {time.monotonic() - t0:.0f} s")
    t1 = time.monotonic()
    _run("bash", "scripts/compose-up", "--build-only", timeout=600)      # cached: seconds
    print(f"again, nothing changed: {time.monotonic() - t1:.0f} s")
    sizes = _run("docker", "image", "ls", "--format", "{{.Repository}}:{{.Tag}} {{.Size}}").stdout
    print("images:\n" + sizes)
    yield
    _run(*COMPOSE, "--profile", "sim", "--profile", "hardware", "down", "--remove-orphans", check=False)
    _run("bash", "scripts/compose-up", "--down", check=False)


def test_sim_profile_in_containers_reaches_the_goal_and_survives_a_killed_planner(built):
    _run("bash", "scripts/compose-up", timeout=600)
    try:
        _wait(lambda: all(_health(s) == "healthy" for s in SERVICES_SIM if s != "router"), 180,
              "every service's healthcheck")
        cfg = load(env={k: v for k, v in os.environ.items() if not k.startswith("DOMPI")})
        truth: list[tuple[float, SimTruth]] = []
        node = Node("compose_watch", cfg, robot="r1", router="tcp/127.0.0.1:7447")
        node.subscribe("sim/truth", SimTruth, lambda m: truth.append((time.time(), m)), depth=256)
        node.start()
        try:
            _wait(lambda: len(truth) > 5, 60, "sim/truth on the host over the router")
            def goal_and_drive():
                _run(*COMPOSE, "exec", "-T", "planner", "dompi", "goal", "10", "0", "--wait", "30", timeout=90)
                _wait(lambda: truth[-1][1].v > 0.3, 60, "the robot to drive")

            def at_rest_after(t0: float) -> float:
                _wait(lambda: truth[-1][0] > t0 + 1.0, 10, "truth after the fault", poll=0.05)
                return next((t for t, m in truth if t >= t0 and abs(m.v) < 0.01 and abs(m.w) < 0.02),
                            math.inf) - t0

            # docker kill: the wheels at rest; docker counts it as a stop by hand (the restart
            # policy does not apply), so it is started again as an operator would
            goal_and_drive()
            t_cmd = time.time()
            cid = _container("planner")
            _run("docker", "kill", cid)
            # from the moment docker says the process ended (the CLI's own round trip is not the robot's)
            ended = json.loads(_run("docker", "inspect", cid).stdout)[0]["State"]["FinishedAt"]
            t_kill = _rfc3339(ended)
            rest = at_rest_after(t_kill)
            print(f"docker kill planner -> wheels at rest {rest:.3f} s after it ended "
                  f"({t_kill - t_cmd:.3f} s after `docker kill` was run)")
            assert rest <= 0.5
            _run(*COMPOSE, "start", "planner")
            _wait(lambda: _health("planner") == "healthy", 120, "the planner started again")
            # a crash (its process killed from the host): docker starts it again by itself
            goal_and_drive()
            pid = json.loads(_run("docker", "inspect", _container("planner")).stdout)[0]["State"]["Pid"]
            t_kill = time.time()
            os.kill(pid, 9)
            rest = at_rest_after(t_kill)
            print(f"planner process killed -> wheels at rest {rest:.3f} s later")
            assert rest <= 0.5
            _wait(lambda: _health("planner") == "healthy", 120, "docker to start the planner again")
            restarts = json.loads(_run("docker", "inspect", _container("planner")).stdout)[0]["RestartCount"]
            print(f"planner restarted by docker: RestartCount {restarts}")
            assert restarts >= 1
            _run(*COMPOSE, "exec", "-T", "planner", "dompi", "goal", "10", "0", "--wait", "30", timeout=90)
            _wait(lambda: math.hypot(truth[-1][1].x - 10.0, truth[-1][1].y) < 0.5 and abs(truth[-1][1].v) < 0.05,
                  120, "the goal")
        finally:
            node.close()
        # docker stop: SIGTERM reaches the bridge (PID 1), which sends zero and standby and exits
        _run(*COMPOSE, "stop", "base_bridge", timeout=60)
        info = json.loads(_run("docker", "inspect", _container("base_bridge")).stdout)[0]
        logs = _run(*COMPOSE, "logs", "--no-color", "base_bridge").stdout
        assert "planner is gone" in logs
        assert info["State"]["ExitCode"] == 0 and "[base_bridge] INFO closed" in logs, logs[-1500:]
    finally:
        _run(*COMPOSE, "--profile", "sim", "down", "--remove-orphans", check=False)
    assert _run("docker", "ps", "-aq", "--filter", "label=com.docker.compose.project=dompi").stdout.strip() == ""
    nets = _run("docker", "network", "ls", "--format", "{{.Name}}").stdout.split()
    assert not [n for n in nets if n.startswith("dompi")], nets
    left = subprocess.run(["pgrep", "-f", "services.planner|python -m sim"], capture_output=True, text=True).stdout
    assert left.strip() == "", f"processes left: {left}"


def test_hardware_profile_without_devices_says_what_is_missing_and_waits(built):
    try:
        _run(*COMPOSE, "--profile", "hardware", "up", "-d", "router", "planner", "tracker", "lidar-hw",
             "base_bridge-hw", timeout=300)
        _wait(lambda: _health("planner") == "healthy", 180, "the planner")
        time.sleep(15)
        lidar = _run(*COMPOSE, "logs", "--no-color", "lidar-hw").stdout
        bridge = _run(*COMPOSE, "logs", "--no-color", "base_bridge-hw").stdout
        print(lidar[-1500:], bridge[-1500:], sep="\n")
        assert "waiting for the RPLIDAR on /dev/ttyUSB0" in lidar and "no such device" in lidar
        assert "can0" in bridge
        for svc in ("lidar-hw", "base_bridge-hw"):
            info = json.loads(_run("docker", "inspect", _container(svc)).stdout)[0]
            assert info["State"]["Running"], svc               # waiting, not crashed
            assert info["RestartCount"] <= 1, (svc, info["RestartCount"])   # no hot crash loop
    finally:
        _run(*COMPOSE, "--profile", "hardware", "down", "--remove-orphans", check=False)
