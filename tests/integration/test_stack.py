"""The whole stack as users run it (`dompi up --sim`): every service its own process over a
router on a free port, the sim standing in for the devices. End to end, and under faults."""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from dompi.config import load
from dompi.msgs import CmdVel, Odometry, Scan, SimTruth, Tracks
from dompi.node import Node

TIMEOUT_S = 150
# a whole run: a cold start compiles every kernel, then the drive, then the shutdown
pytestmark = pytest.mark.timeout(TIMEOUT_S + 120)


class Up:
    """`dompi up` in the background, its run directory, and a bus watcher on its router."""

    def __init__(self, tmp: Path, *extra: str, env: dict | None = None):
        self.dir = tmp / "run"
        self.out = open(tmp / "up.out", "wb")
        argv = [sys.executable, "-m", "dompi", "up", "--sim", "--scenario", "crossing_walk",
                "--until-goal", "--port", "0", "--run-dir", str(self.dir), "--timeout", str(TIMEOUT_S),
                "--quiet", *extra]
        self.proc = subprocess.Popen(argv, stdout=self.out, stderr=subprocess.STDOUT,
                                     env=dict(os.environ, **(env or {})))
        self.tmp = tmp
        self.node = None
        self.truth: list[tuple[float, SimTruth]] = []
        self.arrivals: dict[str, list[float]] = {t: [] for t in ("scan", "tracks", "cmd_vel", "odom", "sim/truth")}

    def state(self) -> dict:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            try:
                return json.loads((self.dir / "up.json").read_text())
            except (OSError, ValueError):
                time.sleep(0.1)
        raise AssertionError("dompi up wrote no up.json: " + self.output())

    def watch(self) -> "Up":
        st = self.state()
        self.node = Node("watch", load(), robot=st["robot"], router=st["router"])

        def keep(topic):
            return lambda m: self.arrivals[topic].append(time.monotonic())

        self.node.subscribe("sim/truth", SimTruth, lambda m: (self.truth.append((time.monotonic(), m)),
                                                               self.arrivals["sim/truth"].append(time.monotonic())), depth=256)
        for topic, cls in (("scan", Scan), ("tracks", Tracks), ("cmd_vel", CmdVel), ("odom", Odometry)):
            self.node.subscribe(topic, cls, keep(topic), depth=256)
        self.node.start()
        return self

    def wait_for(self, pred, timeout: float) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if pred():
                return True
            if self.proc.poll() is not None:
                return pred()
            time.sleep(0.02)
        return pred()

    def moving(self, v: float = 0.5) -> bool:
        return bool(self.truth) and self.truth[-1][1].v > v

    def kill(self, service: str) -> float:
        pid = self.state()["pids"][service]
        os.kill(pid, signal.SIGKILL)
        return time.monotonic()

    def stopped_after(self, t: float) -> float | None:
        """Seconds from ``t`` to the first truth with the body at rest."""
        for at, m in self.truth:
            if at >= t and abs(m.v) < 0.02 and abs(m.w) < 0.05:
                return at - t
        return None

    def finish(self) -> tuple[int, dict]:
        rc = self.proc.wait(TIMEOUT_S + 60)
        outcome = json.loads((self.dir / "outcome.json").read_text())
        return rc, outcome

    def output(self) -> str:
        self.out.flush()
        return (self.tmp / "up.out").read_text(errors="replace")

    def close(self) -> None:
        if self.node is not None:
            self.node.close()
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
        self.out.close()


@pytest.fixture
def up_factory(tmp_path):
    made = []

    def make(*extra, env=None):
        u = Up(tmp_path, *extra, env=env)
        made.append(u)
        return u

    yield make
    for u in made:
        u.close()


def test_crossing_walk_end_to_end_with_its_recording(up_factory, tmp_path):
    rrd = tmp_path / "run.rrd"
    up = up_factory("--rerun", str(rrd))
    rc, outcome = up.finish()
    out = up.output()
    assert rc == 0, out[-3000:]
    assert outcome["reached"] and not outcome["collided"] and outcome["success"]
    assert outcome["min_distance_m"] is not None and outcome["min_distance_m"] > 0.0
    assert "outcome    | goal reached in" in out and "min distance to a person" in out
    logs = {name: (up.dir / "logs" / f"{name}.log").read_text()
            for name in ("router", "sim", "lidar", "tracker", "planner", "base_bridge", "viz")}
    assert all(text.strip() for name, text in logs.items() if name != "router"), \
        [n for n, t in logs.items() if not t.strip()]           # each service ran and spoke
    stamped = re.compile(r"^\d\d:\d\d:\d\d\.\d{3} ")               # "12:00:01.234 [planner] INFO ..."
    assert all(stamped.match(ln) for text in logs.values() for ln in text.splitlines()), logs["planner"][:500]
    assert "Traceback" not in out
    # a healthy start is quiet: devices that come up after their service are waited for at info
    # level, no fault is a fault before the first command; what remains is the planner's slow
    # cycles (load-dependent) and the bridge noticing, at the stop, that the planner is gone
    expected = ("slow cycle", "planner is gone")
    warnings = [f"{n}: {ln}" for n, text in logs.items() for ln in text.splitlines()
                if ("WARNING" in ln or "ERROR" in ln) and not any(e in ln for e in expected)]
    assert not warnings, warnings
    assert "goal received: 1 person starts walking" in logs["sim"]
    rerun = shutil.which("rerun") or str(Path(sys.executable).parent / "rerun")
    assert subprocess.run([rerun, "rrd", "verify", str(rrd)], capture_output=True).returncode == 0
    listing = subprocess.run([rerun, "rrd", "print", str(rrd)], capture_output=True, text=True).stdout
    for entity in ("/world/scan", "/world/robot", "/world/tracks", "/world/tracks/velocity",
                   "/world/plan/predictions", "/world/plan/samples", "/world/plan/chosen",
                   "/world/plan/reference", "/plots/cmd_vel/v", "/plots/cmd_vel/w", "/plots/cycle_ms",
                   "/plots/nearest_person_m", "/world/safety/field", "/plots/cmd_vel/v_sent"):
        assert f" - {entity} " in listing, f"{entity} missing from the recording"


def test_secure_profile_reaches_the_goal_with_every_link_mutual_tls(up_factory):
    up = up_factory("--secure")
    rc, outcome = up.finish()
    out = up.output()
    assert rc == 0, out[-3000:]
    assert outcome["reached"] and not outcome["collided"]
    assert "router tls/localhost:" in out
    logs = {name: (up.dir / "logs" / f"{name}.log").read_text()
            for name in ("router", "sim", "lidar", "tracker", "planner", "base_bridge")}
    assert "secure: mutual TLS against" in logs["router"] and "access control deny by default" in logs["router"]
    for name in ("sim", "lidar", "tracker", "planner", "base_bridge"):
        assert "connected to tls/localhost:" in logs[name], name
    assert "refused a TLS connection" not in logs["router"]     # no probe, no stranger
    assert (up.dir / "certs" / "planner.r1.crt").exists()


def kill_mid_run(up: Up, service: str, limit_s: float) -> tuple[int, dict, str]:
    """Kill ``service`` while the robot drives; the wheels must be at rest within ``limit_s``,
    then the run goes on to its end."""
    assert up.wait_for(lambda: up.moving() and up.truth[-1][1].x > 0.8, 60), up.output()[-3000:]
    t_kill = up.kill(service)
    assert up.wait_for(lambda: up.stopped_after(t_kill) is not None, 3)
    stop_s = up.stopped_after(t_kill)
    print(f"{service} kill -9 -> wheels at rest after {stop_s * 1000:.0f} ms")
    assert stop_s <= limit_s
    rc, outcome = up.finish()
    out = up.output()
    assert rc == 0 and outcome["reached"] and not outcome["collided"], out[-3000:]
    assert outcome["restarts"].get(service, 0) >= 1 and f"{service} exited with code -9" in out
    return rc, outcome, out


def test_killed_planner_stops_the_wheels_and_is_restarted(up_factory):
    up = up_factory(env={"DOMPI__SIM__SERVICE__TRUTH_HZ": "100"}).watch()
    kill_mid_run(up, "planner", 0.3)          # the bridge sees its liveliness token go


def test_killed_bridge_lets_the_firmware_stop_the_wheels_and_is_restarted(up_factory):
    up = up_factory(env={"DOMPI__SIM__SERVICE__TRUTH_HZ": "100"}).watch()
    kill_mid_run(up, "base_bridge", 0.5)      # the firmware's command watchdog
    bridge_log = (up.dir / "logs" / "base_bridge.log").read_text()
    assert "continued the odom frame" in bridge_log


def test_router_restart_every_service_resumes_within_three_seconds(up_factory):
    up = up_factory().watch()
    assert up.wait_for(lambda: up.moving(0.3), 60), up.output()[-3000:]
    router_pid = up.state()["pids"]["router"]
    os.kill(router_pid, signal.SIGKILL)
    t_kill = time.monotonic()
    assert up.wait_for(lambda: up.state()["pids"]["router"] != router_pid, 5)
    assert up.wait_for(lambda: all(any(t > t_kill + 0.2 for t in ts) for ts in up.arrivals.values()), 10)
    t_back = time.monotonic()
    resumed = {k: min(t for t in ts if t > t_kill + 0.2) - t_kill for k, ts in up.arrivals.items()}
    print("router kill -9 -> first message per topic (s):", {k: round(v, 2) for k, v in resumed.items()})
    # the launcher restarts the router within ~0.5 s; then every service is back within 3 s
    assert max(resumed.values()) <= 0.5 + 3.0 + 0.5, resumed
    assert t_back - t_kill < 10
    rc, outcome = up.finish()
    assert rc == 0 and outcome["restarts"].get("router", 0) >= 1, up.output()[-3000:]
    assert not any(outcome["restarts"].get(s) for s in ("sim", "lidar", "tracker", "planner", "base_bridge"))


def test_ctrl_c_stops_everything_and_says_so(up_factory, tmp_path):
    from services.base_bridge import checkpoint

    # the run directory of an earlier run, its robot left at the goal: a new simulated world
    # starts the robot at the scenario's start, so that pose must not be taken up
    checkpoint.save(tmp_path / "run" / "odom.json", {"x": 9.8, "y": 0.03, "theta": -0.14,
                                                     "left_mm": 10350, "right_mm": 10200})
    up = up_factory().watch()
    assert up.wait_for(lambda: up.moving(0.3), 60), up.output()[-3000:]
    bridge_log = (up.dir / "logs" / "base_bridge.log").read_text()
    assert "no recent odometry checkpoint" in bridge_log and "x 9.80" not in bridge_log, bridge_log
    pids = up.state()["pids"]
    up.proc.send_signal(signal.SIGINT)
    rc = up.proc.wait(30)
    out = up.output()
    assert rc == 1                                         # interrupted before the goal: no success
    assert "SIGINT: stopping everything" in out and "goal NOT reached (stopped)" in out
    for name, pid in pids.items():
        try:
            os.kill(pid, 0)
            alive = True
        except ProcessLookupError:
            alive = False
        assert not alive, f"{name} (pid {pid}) outlived dompi up"
    assert json.loads((up.dir / "outcome.json").read_text())["reason"] == "stopped"


def test_garbage_on_every_topic_kills_nobody(up_factory, tmp_path):
    up = up_factory().watch()
    assert up.wait_for(lambda: up.moving(0.3), 60), up.output()[-3000:]
    st = up.state()
    helpers = Path(__file__).with_name("helpers.py")
    garbage = subprocess.Popen([sys.executable, str(helpers), "garbage", "0.01"],
                               env=dict(os.environ, DOMPI_ROUTER=st["router"], DOMPI_ROBOT=st["robot"]),
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(5.0)
        from dompi.tools.stats import query_stats
        drops = {}
        for service in ("tracker", "planner", "base_bridge", "sim"):
            stats = query_stats(up.node.session, st["robot"], service, 2.0)
            assert stats is not None, f"{service} does not answer stats"
            drops[service] = sum(s["dropped_decode"] for s in stats["subscriptions"].values())
        print("decode drops after 5 s of garbage:", drops)
        assert all(v > 0 for v in drops.values()), drops
        t = time.monotonic()
        assert up.wait_for(lambda: any(a > t for a in up.arrivals["cmd_vel"]), 2)   # still commanding
    finally:
        garbage.kill()
        garbage.wait()
    rc, outcome = up.finish()
    assert not outcome["restarts"], outcome
    assert rc == 0, up.output()[-3000:]


def test_a_new_sim_world_removes_the_bridge_s_checkpoint(spawn, tmp_path):
    """Compose's sim profile keeps the bridge's checkpoint in a volume across runs; a new world
    starts the robot at the scenario's start, so the sim removes the last run's checkpoint."""
    from conftest import Proc, bus_env

    state = tmp_path / "odom.json"
    state.write_text('{"x": 9.78, "y": 0.0, "theta": 0.0}')
    env = dict(bus_env(spawn.endpoint, spawn.robot), DOMPI__SIM__SERVICE__BRIDGE_STATE_FILE=str(state),
               DOMPI__SIM__SERVICE__CHASSIS="tcp:127.0.0.1:0", DOMPI__SIM__SERVICE__LIDAR="tcp:127.0.0.1:0")
    sim = Proc([sys.executable, "-m", "sim"], env, tmp_path, "sim")
    try:
        assert sim.wait_for("checkpoint", 60, stream="stderr"), sim.stderr()
        assert not state.exists()
        assert f"a new world: the bridge's checkpoint {state} is gone" in sim.stderr()
    finally:
        sim.close()
