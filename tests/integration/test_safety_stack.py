"""The safety layer in the base bridge, with real processes: the real-time sim (the simulated
chassis behind SLCAN, the RPLIDAR emulator), the lidar service, the bridge, and a rogue
publisher that knows nothing of obstacles. No planner runs: nothing else keeps the robot off
the wall."""

from __future__ import annotations

import json
import signal
import sys
import time

import pytest

from conftest import Proc, bus_env, start_bridge, wait_until
from dompi.config import load
from dompi.msgs import Safety, SimTruth
from dompi.node import Node
from dompi.router import free_port
from dompi.safety import SafetyParams
from dompi.tools.stats import query_stats

pytestmark = pytest.mark.timeout(240)

WALL_X = 3.5          # the wall's centre line; it is 0.1 m thick
ROOM = """name: wall_ahead
description: a closed room; the robot starts facing a wall 3.5 m ahead
timeout_s: 120
robot: {start: [0.0, 0.0, 0.0], goal: [2.0, 0.0], goal_tolerance_m: 0.25}
world:
  bounds: [-2.0, -3.0, 4.0, 3.0]
  walls:
    - {from: [3.5, -2.5], to: [3.5, 2.5]}
    - {from: [-1.5, -2.5], to: [-1.5, 2.5]}
    - {from: [-1.5, -2.5], to: [3.5, -2.5]}
    - {from: [-1.5, 2.5], to: [3.5, 2.5]}
"""


class Truth:
    def __init__(self, spawn):
        self.truth: list[SimTruth] = []
        self.safety: list[Safety] = []
        self.node = Node("watch", load(), robot=spawn.robot, router=spawn.endpoint)
        self.node.subscribe("sim/truth", SimTruth, self.truth.append, depth=256)
        self.node.subscribe("safety", Safety, self.safety.append, depth=256)
        self.node.start()

    def last(self) -> SimTruth | None:
        return self.truth[-1] if self.truth else None

    def close(self) -> None:
        self.node.close()


@pytest.fixture
def room_stack(spawn, tmp_path):
    """sim + lidar + bridge (safety on) in the wall room; yields a dict of the processes."""
    scenario = tmp_path / "wall_ahead.yaml"
    scenario.write_text(ROOM)
    chassis, lidar = free_port(), free_port()
    base = bus_env(spawn.endpoint, spawn.robot)
    procs = {}

    def start(name, module, **env):
        procs[name] = Proc([sys.executable, "-m", module], {**base, **env}, tmp_path, name)
        return procs[name]

    start("sim", "sim", DOMPI__SIM__SERVICE__CHASSIS=f"tcp:127.0.0.1:{chassis}",
          DOMPI__SIM__SERVICE__LIDAR=f"tcp:127.0.0.1:{lidar}", DOMPI__SIM__SERVICE__SCENARIO=str(scenario))
    start("lidar", "services.lidar", LIDAR_PORT=f"socket://127.0.0.1:{lidar}")
    start("base_bridge", "services.base_bridge", CAN_INTERFACE="slcan",
          CAN_CHANNEL=f"socket://127.0.0.1:{chassis}", DOMPI__SAFETY__ENABLED="true")
    procs["start"] = start
    procs["lidar_port"] = lidar
    yield procs
    for p in procs.values():
        if isinstance(p, Proc):
            p.close()


def _logs(procs) -> str:
    return "\n".join(f"--- {n}\n{p.stderr()[-2000:]}" for n, p in procs.items() if isinstance(p, Proc))


def test_a_rogue_full_speed_command_at_a_wall_stops_short_with_the_margin(spawn, room_stack):
    watch = Truth(spawn)
    try:
        assert wait_until(lambda: watch.safety and watch.safety[-1].action == "clear", 90), _logs(room_stack)
        rogue = spawn("cmd_pub", "1.0", "0.0")
        assert wait_until(lambda: watch.last() and watch.last().x > 0.5, 20), _logs(room_stack)
        # driven at 1 m/s (the bridge's limit) at the wall, it must come to rest and stay there
        assert wait_until(lambda: watch.last().x > 1.5 and abs(watch.last().v) < 0.01, 20), _logs(room_stack)
        time.sleep(1.5)
        t = watch.last()
        rogue.close()
        p = load().section("safety", SafetyParams)
        gap = (WALL_X - 0.05) - (t.x + load().footprint.length_m / 2)   # wall face to front bumper
        peak = max(s.v for s in watch.truth)
        print(f"stopped at x {t.x:.3f}: {gap:.3f} m from the wall (margin {p.margin_m} m), "
              f"peak speed {peak:.2f} m/s")
        assert not any(s.collision for s in watch.truth)
        assert abs(t.v) < 0.01 and abs(t.w) < 0.02
        # the configured margin, less the lidar's noise (1 % of range) and the braking's slack
        assert p.margin_m - 0.05 <= gap <= p.margin_m + 0.45
        assert peak > 0.6                                 # it did drive fast: this is not a freeze
        actions = {s.action for s in watch.safety}
        assert "slowdown" in actions and actions & {"approach", "stop"}, actions   # capped, then limited
    finally:
        watch.close()


def test_a_killed_lidar_stops_the_robot_within_half_a_second_and_it_moves_again(spawn, room_stack):
    watch = Truth(spawn)
    try:
        assert wait_until(lambda: watch.safety and watch.safety[-1].action == "clear", 90), _logs(room_stack)
        # drive slowly backwards and round: away from the wall, inside the room
        rogue = spawn("cmd_pub", "0.3", "0.6")
        assert wait_until(lambda: watch.last() and abs(watch.last().v) > 0.25, 20), _logs(room_stack)
        room_stack["lidar"].popen.send_signal(signal.SIGKILL)
        t_kill = time.time()
        room_stack["lidar"].popen.wait()
        assert wait_until(lambda: abs(watch.last().v) < 0.02 and abs(watch.last().w) < 0.05, 3.0)
        at_rest = next(s.stamp for s in watch.truth if s.stamp > t_kill
                       and abs(s.v) < 0.02 and abs(s.w) < 0.05)
        print(f"lidar kill -9 -> at rest after {at_rest - t_kill:.3f} s")
        assert at_rest - t_kill <= 0.5
        assert watch.safety[-1].action == "no_scan"
        # the lidar comes back: so do the scans, and the robot drives on
        room_stack["start"]("lidar2", "services.lidar", LIDAR_PORT=f"socket://127.0.0.1:{room_stack['lidar_port']}")
        assert wait_until(lambda: abs(watch.last().v) > 0.2, 30), _logs(room_stack)
        rogue.close()
        assert not any(s.collision for s in watch.truth)
    finally:
        watch.close()


def test_absurd_scans_never_crash_the_bridge_are_counted_and_never_clear_the_field(spawn, chassis):
    bridge = start_bridge(spawn, chassis.adapter.endpoint.url, safety=True)
    try:
        assert bridge.wait_for("safety layer on", 60, stream="stderr"), bridge.stderr()
        pub = spawn("cmd_pub", "0.4", "0.0")
        scans = spawn("scan_pub", "room:2,zeros:1.5,inf:1.5,short:1.5,room:2")
        assert scans.wait_for("done", 60), scans.stderr()
        phases = {}
        for line in scans.stdout().splitlines():
            if line.startswith("phase "):
                _, kind, t = line.split()
                phases.setdefault(kind, []).append(float(t))
        cmds = list(chassis.commands)

        def moving(t0, t1):
            return [c for c in cmds if t0 <= c[0] < t1 and c[1] > 0.0]

        room0, zeros, room1 = phases["room"][0], phases["zeros"][0], phases["room"][1]
        assert phases["zeros"][0] < phases["inf"][0] < phases["short"][0] < room1
        assert moving(room0 + 0.5, zeros), "valid scans of an open room should let the command through"
        # 0.3 s after the last valid scan the layer stops the robot, and no absurd scan revives it
        assert not moving(zeros + 0.3 + 0.05, room1)
        assert moving(room1 + 0.3, room1 + 2.0)
        assert bridge.popen.poll() is None
        stats = bridge_stats(spawn)
        bad = stats["safety"]["bad_scans"]
        sent = json.loads(scans.stdout().split("done ", 1)[1].splitlines()[0])
        sent_bad = sent["zeros"] + sent["inf"] + sent["short"]
        print(f"bad scans counted: {bad} of {sent_bad} sent")
        assert sent_bad >= 3 and sent_bad - 2 <= bad <= sent_bad     # each one counted
        pub.close()
    finally:
        bridge.close()


def test_the_layer_can_be_switched_off_by_parameter_and_says_so(spawn, chassis):
    bridge = start_bridge(spawn, chassis.adapter.endpoint.url, safety=False)
    try:
        assert bridge.wait_for("safety layer OFF", 60, stream="stderr"), bridge.stderr()
        pub = spawn("cmd_pub", "0.4", "0.0")
        assert wait_until(lambda: any(c[1] > 0.3 for c in chassis.commands), 20), bridge.stderr()
        pub.close()
    finally:
        bridge.close()


def bridge_stats(spawn) -> dict:
    with Node("stats_probe", load(), robot=spawn.robot, router=spawn.endpoint) as node:
        return query_stats(node.session, spawn.robot, "base_bridge") or {}
