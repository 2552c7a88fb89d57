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


def _containers() -> dict[str, str]:
    """Each service's container id, found by compose's labels with the docker CLI in one call:
    `docker-compose ps` is a Python program that costs about 1 s of CPU a call, and polling it
    for every service made the test itself a core's load beside the stack it waits for."""
    out = _run("docker", "ps", "-a", "--filter", f"label=com.docker.compose.project={ENV['COMPOSE_PROJECT_NAME']}",
               "--format", '{{.ID}} {{.Label "com.docker.compose.service"}}').stdout
    return {service: cid for cid, _, service in (line.partition(" ") for line in out.splitlines())}


def _container(service: str) -> str:
    return _containers().get(service, "")


def _state(service: str, ids: dict[str, str] | None = None) -> dict | None:
    """docker's State of the service's container; None when it has none. `ids` (from
    `_containers`) spares a `docker ps` per service when several are asked in turn."""
    cid = (ids if ids is not None else _containers()).get(service, "")
    return json.loads(_run("docker", "inspect", cid).stdout)[0]["State"] if cid else None


def _all_healthy(services) -> bool:
    """Whether every service's container reports healthy: one `docker ps` and one `docker inspect`."""
    ids = _containers()
    if any(s not in ids for s in services):
        return False
    states = json.loads(_run("docker", "inspect", *(ids[s] for s in services)).stdout)
    return all(_status(st["State"]) == "healthy" for st in states)


def _status(state: dict | None) -> str:
    if state is None:
        return "absent"
    return (state.get("Health") or {}).get("Status", state["Status"])


def _health(service: str) -> str:
    return _status(_state(service))


def _rfc3339(text: str) -> float:
    """Docker's timestamps (nanoseconds, Z) as epoch seconds."""
    import datetime as dt
    head, _, frac = text.rstrip("Z").partition(".")
    base = dt.datetime.strptime(head, "%Y-%m-%dT%H:%M:%S").replace(tzinfo=dt.timezone.utc).timestamp()
    return base + (float("0." + frac) if frac else 0.0)


def _wait(pred, timeout: float, what: str, poll: float = 0.5, explain=None):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if pred():
            return
        time.sleep(poll)
    raise AssertionError(f"timed out after {timeout:g} s waiting for {what}"
                         + (f"\n{explain()}" if explain else ""))


def _health_report(services) -> str:
    """Each service's health, and for one that is not healthy its last health probes and log
    lines: a red run on a slow host then says which service and why, not only that one was late."""
    lines = []
    ids = _containers()
    for s in services:
        cid = ids.get(s, "")
        state = _state(s, ids)
        status = _status(state)
        lines.append(f"{s}: {status}")
        if status in ("healthy", "absent"):
            continue
        for probe in (state.get("Health") or {}).get("Log", [])[-3:]:
            lines.append(f"  probe rc {probe.get('ExitCode')}: {probe.get('Output', '').strip()[-300:]}")
        logs = _run("docker", "logs", "--tail", "15", cid, check=False)
        lines += ["  | " + ln for ln in (logs.stdout + logs.stderr).splitlines()[-15:]]
    return "\n".join(lines)


def _dangling_images(since: float) -> list[str]:
    """The untagged images created at or after `since` (epoch seconds): judged by creation time,
    not by a list taken before the build, because dockerd may not run yet when the build starts
    (compose-up starts it) and an earlier run on the same host may have left one of its own."""
    ids = _run("docker", "image", "ls", "-q", "--filter", "dangling=true").stdout.split()
    if not ids:
        return []
    out = _run("docker", "image", "inspect", "--format", "{{.Id}} {{.Created}}", *ids).stdout
    return [i for i, _, created in (ln.partition(" ") for ln in out.splitlines()) if _rfc3339(created) >= since]


@pytest.fixture(scope="module")
def built():
    _need_root()
    # the image this build replaces (a code change since) is left untagged, but it is older
    started = time.time()
    t0 = time.monotonic()
    _run("bash", "scripts/compose-up", "--build-only", timeout=2400)
    print(f"compose-up --build-only: {time.monotonic() - t0:.0f} s")
    # one image and no staged copy of the venv beside it: a build stage of its own left a 2.5 GB
    # untagged image, and the build then needed 6.8 GB of disk at its peak
    assert not _dangling_images(since=started), _run("docker", "image", "ls").stdout
    t1 = time.monotonic()
    _run("bash", "scripts/compose-up", "--build-only", timeout=600)      # cached: seconds
    print(f"again, nothing changed: {time.monotonic() - t1:.0f} s")
    sizes = _run("docker", "image", "ls", "--format", "{{.Repository}}:{{.Tag}} {{.Size}}").stdout
    print("images:\n" + sizes)
    yield
    _run(*COMPOSE, "--profile", "sim", "--profile", "hardware", "down", "--remove-orphans", check=False)
    _run("bash", "scripts/compose-up", "--down", check=False)


def _ports_taken_on_the_host() -> list[str]:
    """The host network is shared: a process left listening on the stack's ports (the router,
    the sim's chassis and lidar) would make a container fail to bind and never turn healthy."""
    import psutil
    taken = []
    for c in psutil.net_connections(kind="tcp"):
        if c.status == psutil.CONN_LISTEN and c.laddr.port in (7447, 5760, 5761):
            try:
                who = psutil.Process(c.pid).cmdline() if c.pid else ["?"]
            except psutil.NoSuchProcess:
                who = ["(gone)"]
            taken.append(f"port {c.laddr.port}: pid {c.pid} {' '.join(who)[:120]}")
    return taken


def test_sim_profile_in_containers_reaches_the_goal_and_survives_a_killed_planner(built):
    taken = _ports_taken_on_the_host()
    assert not taken, taken
    _run("bash", "scripts/compose-up", timeout=600)
    try:
        # about 60 s alone on a 2-core host; 300 s leaves a host twice as slow and loaded room
        waited = [s for s in SERVICES_SIM if s != "router"]
        t0 = time.monotonic()
        _wait(lambda: _all_healthy(waited), 300, "every service's healthcheck", poll=2.0,
              explain=lambda: _health_report(SERVICES_SIM))
        print(f"every service healthy {time.monotonic() - t0:.0f} s after compose-up returned")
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
