"""The stack split over three test hosts (network namespaces), secure profile on: a robot host
(its router, the sim, the lidar, the base bridge), a compute host (tracker, planner) and an
operator host (its own router meshed with the robot's over mutual TLS, the Rerun view saving a
recording, ``dompi goal``, and a ground-truth watcher). The operator's link is shaped 5 ± 2 ms with
1 % loss and the compute link 0.5 ms, where the kernel has ``tc netem``.

Link faults: the operator's link cut for 2 s mid-run (the robot carries on with its goal, the
view catches up), then the compute link cut for 2 s (the wheels at rest within 0.5 s: the bridge's
command timeout and the chassis' quick stop; then the robot resumes and reaches its goal)."""

from __future__ import annotations

import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hosts import Hosts, root_reason

from dompi import certs

HELPERS = Path(__file__).parent / "helpers.py"
ROBOT = "r1"
GOAL = (10.0, 0.0)             # crossing_walk's goal in odom (python -m sim --check-config)
CHASSIS_PORT, LIDAR_PORT = 5760, 5761


def _need_root():
    reason = root_reason()
    if reason:
        if os.environ.get("CI"):
            pytest.fail(reason)          # CI runs as root: a skip there would hide a lost test
        pytest.skip(reason)


def _lines(path: Path) -> list[dict]:
    out = []
    for line in path.read_text(errors="replace").splitlines():
        if line.startswith("{"):
            try:
                out.append(json.loads(line))
            except ValueError:
                pass
    return out


def _wait(pred, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if pred():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")


@pytest.fixture
def hosts():
    _need_root()
    h = Hosts(["robot", "compute", "operator"]).make()
    try:
        yield h
    finally:
        h.remove()
        assert h.left() == [], f"namespaces left behind: {h.left()}"


@pytest.mark.timeout(400)
@pytest.mark.parametrize("split", [True, False], ids=["three-hosts", "one-host"])
def test_crossing_walk_across_three_hosts_with_link_faults(hosts, tmp_path, split):
    """``one-host``: the same processes, routers and certificates all on the robot's host, for
    the latency beside (no link faults there: nothing to cut)."""
    site = tmp_path / "certs"
    if not split:
        place = {"robot": "robot", "compute": "robot", "operator": "robot"}
    else:
        place = {h: h for h in ("robot", "compute", "operator")}
    robot_ip = hosts.address("robot")
    operator_ip = hosts.address("operator") if split else robot_ip
    certs.site(site, [ROBOT], hosts=("localhost", "127.0.0.1", robot_ip, operator_ip))
    shaped = {"operator": hosts.shape("operator", ["delay", "5ms", "2ms", "loss", "1%"]),
              "compute": hosts.shape("compute", ["delay", "0.5ms"])} if split else {}
    print("links:", hosts.shaping)
    robot_router = f"tls/{robot_ip}:7447"
    operator_router = f"tls/{operator_ip}:{7447 if split else 7448}"
    base = dict(os.environ, PYTHONUNBUFFERED="1", DOMPI_CERTS=str(site), DOMPI_ROBOT=ROBOT,
                DOMPI__NODE__LOG_THROTTLE_S="1.0")
    logs = tmp_path / "logs"
    logs.mkdir()
    py = sys.executable

    def start(host, name, argv, router, **env):
        return hosts.popen(place[host], [py, *argv], dict(base, DOMPI_ROUTER=router, **env), logs / f"{name}.log")

    def log(name):
        return (logs / f"{name}.log").read_text(errors="replace")

    try:
        start("robot", "router", ["-m", "dompi", "router", "--listen", robot_router, "--certs", str(site),
                                  "--robot", ROBOT, "--peer", "router.operator"], "")
        _wait(lambda: "listening on" in log("router"), 20, "the robot's router")
        start("operator", "router_operator", ["-m", "dompi", "router", "--listen", operator_router,
                                              "--certs", str(site), "--robot", ROBOT, "--identity",
                                              "router.operator", "--peer", f"router.{ROBOT}",
                                              "--connect", robot_router], "")
        _wait(lambda: "listening on" in log("router_operator"), 20, "the operator's router")
        start("robot", "sim", ["-m", "sim", "--scenario", "crossing_walk"], robot_router,
              DOMPI__SIM__SERVICE__CHASSIS=f"tcp:127.0.0.1:{CHASSIS_PORT}",
              DOMPI__SIM__SERVICE__LIDAR=f"tcp:127.0.0.1:{LIDAR_PORT}")
        start("robot", "lidar", ["-m", "services.lidar"], robot_router,
              LIDAR_PORT=f"socket://127.0.0.1:{LIDAR_PORT}")
        start("robot", "base_bridge", ["-m", "services.base_bridge"], robot_router,
              CAN_INTERFACE="slcan", CAN_CHANNEL=f"socket://127.0.0.1:{CHASSIS_PORT}",
              DOMPI__BASE_BRIDGE__STATE_FILE=str(tmp_path / "odom.json"))
        start("compute", "tracker", ["-m", "services.tracker"], robot_router)
        start("compute", "planner", ["-m", "services.planner"], robot_router)
        recording = tmp_path / "operator.rrd"
        viz = start("operator", "viz", ["-m", "services.viz", "--save", str(recording)], operator_router)
        start("operator", "truth_watch", [str(HELPERS), "truth_watch"], operator_router)
        start("robot", "latency_watch", [str(HELPERS), "latency_watch"], robot_router)
        for name in ("sim", "lidar", "base_bridge", "tracker", "planner", "viz", "truth_watch",
                     "latency_watch"):
            _wait(lambda n=name: "connected to tls/" in log(n), 60, f"{name} to connect over TLS")
        _wait(lambda: "planner is alive" in log("base_bridge"), 60, "the bridge to see the planner")
        truth = lambda: [r for r in _lines(logs / "truth_watch.log") if "x" in r]   # noqa: E731
        _wait(lambda: len(truth()) > 10, 30, "ground truth at the operator's host")

        goal = hosts.popen(place["operator"], [py, "-m", "dompi", "goal", str(GOAL[0]), str(GOAL[1]), "--wait", "60"],
                           dict(base, DOMPI_ROUTER=operator_router), logs / "goal.log")
        assert goal.wait(90) == 0, log("goal")
        _wait(lambda: truth()[-1]["v"] > 0.3, 60, "the robot to drive off")

        # --- scan (robot) -> tracker, planner (compute) -> cmd_vel back at the robot's host
        time.sleep(3.0)
        lat = np.array([r["lat"] for r in _lines(logs / "latency_watch.log")]) * 1e3
        assert lat.size > 20, "no cmd_vel planned from a scan reached the robot's host"
        # (every host shares this machine's cores with the view's recording and two routers)
        print(f"scan -> cmd_vel at the robot's host, {'three hosts' if split else 'one host'}: p50 {np.percentile(lat, 50):.1f} ms, "
              f"p99 {np.percentile(lat, 99):.1f} ms, max {lat.max():.1f} ms (n {lat.size})")
        assert np.percentile(lat, 50) < 100
        if not split:
            _wait(lambda: any(r.get("status", "").startswith("goal reached")
                              for r in _lines(logs / "truth_watch.log")), 120, "the goal")
            return

        # --- the operator's link: the robot carries on, the view catches up
        t_cut = hosts.cut("operator")
        x_cut = truth()[-1]["x"]
        time.sleep(2.0)
        hosts.mend("operator")
        _wait(lambda: truth()[-1]["t"] > t_cut + 2.0, 30, "the operator's view to catch up")
        seen = truth()
        in_gap = sum(t_cut + 0.2 < r["t"] < t_cut + 2.0 for r in seen)
        x_back = next(r["x"] for r in seen if r["t"] > t_cut + 2.0)
        print(f"operator link cut 2 s at x={x_cut:.2f}: at x={x_back:.2f} when it came back "
              f"({in_gap} samples from the cut delivered late)")
        assert x_back > x_cut + 0.3, "the robot stopped when the operator's link went"

        # --- the compute link: the wheels at rest within 0.5 s, then on again to the goal
        _wait(lambda: truth()[-1]["v"] > 0.3, 60, "the robot to drive again")
        t_cut = hosts.cut("compute")
        time.sleep(2.0)
        t_mend = hosts.mend("compute")
        _wait(lambda: truth()[-1]["t"] > t_mend, 30, "truth after the compute link is back")
        during = [r for r in truth() if t_cut <= r["t"] <= t_mend]
        at_rest = next((r["t"] for r in during if abs(r["v"]) < 0.01 and abs(r["w"]) < 0.01), math.inf)
        print(f"compute link cut: wheels at rest {at_rest - t_cut:.3f} s later "
              f"(v at the cut {during[0]['v']:.2f} m/s)")
        assert at_rest - t_cut <= 0.5
        assert all(abs(r["v"]) < 0.01 for r in during if r["t"] > at_rest + 0.05), "it moved while cut off"

        def arrived() -> bool:
            r = truth()[-1]
            return math.hypot(r["x"] - GOAL[0], r["y"] - GOAL[1]) < 0.5 and abs(r["v"]) < 0.05
        _wait(arrived, 120, "the goal after the compute link came back")
        statuses = [r["status"] for r in _lines(logs / "truth_watch.log") if "status" in r]
        print("planner statuses seen at the operator:", statuses)
        assert any(s.startswith("goal reached") for s in statuses)
        collisions = sum(r["c"] for r in truth())
        print(f"collision samples: {collisions}; links {hosts.shaping}")
        viz.terminate()
        viz.wait(30)
        assert recording.stat().st_size > 20_000, "the operator's recording is (nearly) empty"
        for name in ("router", "router_operator"):
            assert "Traceback" not in log(name)
    finally:
        for name in sorted(p.stem for p in logs.glob("*.log")):
            tail = log(name).splitlines()[-8:]
            print(f"--- {name}\n" + "\n".join(tail))
    if not all(shaped.values()):
        print("links were not shaped:", hosts.shaping)
