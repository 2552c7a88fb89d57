"""The base bridge as a real process: python-can slcan over loopback TCP to the simulated
chassis (the firmware core), cmd_vel from a real publisher process, odom and base/state back."""

from __future__ import annotations

import signal
import sys
import time

import pytest
from conftest import Proc, bus_env, start_bridge, wait_until

from dompi.config import load
from dompi.msgs import BaseState, Odometry
from dompi.node import Node
from dompi.router import free_port
from sim.devices.chassis import SimulatedChassis




class Watch:
    """The bridge's outputs, seen from a node in the test process."""

    def __init__(self, spawn):
        self.odom: list[Odometry] = []
        self.states: list[BaseState] = []
        self.node = Node("watch", load(), robot=spawn.robot, router=spawn.endpoint)
        self.node.subscribe("odom", Odometry, self.odom.append, depth=256)
        self.node.subscribe("base/state", BaseState, self.states.append, depth=64)
        self.node.start()

    def link(self) -> str | None:
        return self.states[-1].can_link if self.states else None

    def close(self) -> None:
        self.node.close()


def nonzero(commands) -> list:
    return [c for c in commands if c[1] != 0.0 or c[2] != 0.0]


def test_cmd_vel_drives_the_chassis_and_odometry_comes_back(spawn, chassis):
    bridge = start_bridge(spawn, chassis.adapter.endpoint.url)
    pub = spawn("cmd_pub", "0.4", "0.3")
    watch = Watch(spawn)
    try:
        assert wait_until(lambda: watch.link() == "ok", 20), bridge.stderr()
        assert wait_until(lambda: watch.odom and watch.odom[-1].v > 0.35, 15), bridge.stderr()
        time.sleep(1.0)
        o = watch.odom[-1]
        assert o.v == pytest.approx(0.4, abs=0.03) and o.w == pytest.approx(0.3, abs=0.03)
        assert o.x > 0.1 and o.theta > 0.1                    # it drove a left arc
        st = watch.states[-1]
        assert st.control_mode == "can" and not st.estop and st.battery_v == pytest.approx(24.5, abs=0.1)
        assert st.fault_bits == 0
        assert chassis.status()["rx_malformed"] == 0
        # 50 Hz motion commands: count them over one second of chassis time
        t_now = time.time()
        recent = [c for c in chassis.commands if c[0] > t_now - 1.0]
        assert 40 <= len(recent) <= 55
        # a clean stop hands the chassis back: zero velocity, then standby
        assert bridge.terminate_timed() < 5.0
        assert wait_until(lambda: chassis.status()["control_mode"] == 0, 2.0)
        assert chassis.commands[-1][1:] == (0.0, 0.0)
    finally:
        watch.close()
        pub.close()
        bridge.close()


def test_stopped_cmd_vel_gives_zero_command_frames_within_a_quarter_second(spawn, chassis):
    bridge = start_bridge(spawn, chassis.adapter.endpoint.url)
    pub = spawn("cmd_pub", "0.5", "0.0", "4.0")
    try:
        assert pub.wait_for("stopped", 40), pub.stderr()
        last_cmd = float(pub.stdout().split("stopped")[1].split()[0])
        time.sleep(0.6)
        cmds = list(chassis.commands)
        moving = nonzero(cmds)
        assert moving and moving[0][1] == pytest.approx(0.5), "the chassis never saw the command"
        first_zero = next(t for t, v, w in cmds if t > moving[-1][0] and v == 0.0 and w == 0.0)
        delay = first_zero - last_cmd
        print(f"cmd_vel stop -> first zero command frame: {delay * 1000:.0f} ms")
        # 0.25 s timeout + one 20 ms command period + loopback transport
        assert delay <= 0.25 + 0.02 + 0.03
        assert all(v == 0.0 for t, v, w in cmds if t > last_cmd + 0.30)
        assert chassis.wheel_speed() < 0.05
    finally:
        pub.close()
        bridge.close()


def test_killed_bridge_lets_the_firmware_watchdog_stop_the_wheels(spawn, chassis):
    bridge = start_bridge(spawn, chassis.adapter.endpoint.url)
    pub = spawn("cmd_pub", "0.6", "0.0")
    try:
        assert wait_until(lambda: chassis.wheel_speed() > 6.0, 30), bridge.stderr()
        bridge.popen.send_signal(signal.SIGKILL)
        t_kill = time.time()
        bridge.popen.wait()
        time.sleep(0.8)
        trace = [(t, s) for t, s in chassis.wheel_trace if t >= t_kill]
        still = next(t for t, s in trace if s < 0.05)
        print(f"bridge kill -9 -> wheels below 0.05 rad/s: {(still - t_kill) * 1000:.0f} ms")
        assert still - t_kill <= 0.5
        s = chassis.status()
        assert s["motors_enabled"] == 0 and s["faults"] & 1      # command timeout, drivers off
    finally:
        pub.close()
        bridge.close()


def test_a_killed_planner_is_answered_by_zero_at_once_not_after_the_timeout(spawn, chassis):
    bridge = start_bridge(spawn, chassis.adapter.endpoint.url)
    planner = spawn("cmd_pub", "0.5", "0.0", "1e9", "planner")   # publishes as the planner would
    try:
        assert wait_until(lambda: chassis.wheel_speed() > 5.0, 30), bridge.stderr()
        planner.popen.send_signal(signal.SIGKILL)
        t_kill = time.time()
        planner.popen.wait()
        time.sleep(0.6)
        cmds = list(chassis.commands)
        first_zero = next(t for t, v, w in cmds if t > t_kill and v == 0.0)
        print(f"planner kill -9 -> first zero command frame: {(first_zero - t_kill) * 1000:.0f} ms")
        assert first_zero - t_kill < 0.15                       # not the 0.25 s cmd_vel timeout
        assert "planner is gone" in bridge.stderr()
    finally:
        planner.close()
        bridge.close()


def test_a_stranger_s_cmd_vel_with_no_planner_alive_is_dropped_and_said(spawn, chassis):
    bridge = start_bridge(spawn, chassis.adapter.endpoint.url)
    stranger = spawn("cmd_pub", "0.5", "0.0", "1e9", "stranger")   # not the configured source
    try:
        assert stranger.wait_for("ready", 20)
        assert wait_until(lambda: "cmd_vel dropped: planner is not alive" in bridge.stderr(), 15), bridge.stderr()
        assert not [c for c in chassis.commands if c[1] != 0.0], "a stranger's command moved the robot"
    finally:
        stranger.close()
        bridge.close()


def test_silent_chassis_and_dropped_link_are_reported_and_recovered(spawn, chassis):
    bridge = start_bridge(spawn, chassis.adapter.endpoint.url)
    pub = spawn("cmd_pub", "0.2", "0.0")
    watch = Watch(spawn)
    try:
        assert wait_until(lambda: watch.link() == "ok", 20), bridge.stderr()
        chassis.silenced_until = time.monotonic() + 1.0        # the chassis stops talking
        assert wait_until(lambda: watch.link() == "silent", 1.0)
        assert wait_until(lambda: watch.link() == "ok", 3.0)
        n_odom = len(watch.odom)
        chassis.adapter.endpoint.drop_client()                  # the USB adapter is pulled
        assert wait_until(lambda: watch.link() == "down", 2.0), bridge.stderr()
        assert wait_until(lambda: watch.link() == "ok", 5.0), bridge.stderr()
        assert wait_until(lambda: len(watch.odom) > n_odom + 20, 3.0)
        assert chassis.adapter.endpoint.connections >= 2
        err = bridge.stderr()
        assert "chassis link silent" in err and "Traceback" not in err
    finally:
        watch.close()
        pub.close()
        bridge.close()


def test_missing_adapter_is_one_line_and_retried(spawn):
    port = free_port()
    bridge = start_bridge(spawn, f"socket://127.0.0.1:{port}")
    chassis = None
    try:
        assert bridge.wait_for("unavailable", 20, stream="stderr"), bridge.stderr()
        time.sleep(1.5)
        chassis = SimulatedChassis()
        chassis.serve_tcp(port=port)
        chassis.start()
        assert wait_until(lambda: chassis.status()["control_mode"] == 1, 10), bridge.stderr()
        err = bridge.stderr()
        assert "Traceback" not in err
        assert all(len(line) < 300 for line in err.splitlines() if "unavailable" in line)
    finally:
        bridge.close()
        if chassis is not None:
            chassis.close()


def test_over_a_pty_to_the_chassis_process(spawn, tmp_path):
    """The other transport: python-can slcan on a pty served by `python -m sim.devices.chassis`."""
    link = tmp_path / "slcan0"
    chassis = Proc([sys.executable, "-m", "sim.devices.chassis", "--pty", str(link), "--status-every", "0.5"],
                   bus_env(spawn.endpoint, spawn.robot), spawn.workdir, "chassis")
    bridge = None
    watch = None
    try:
        assert chassis.wait_for("simulated chassis on", 30, stream="stderr"), chassis.stderr()
        bridge = start_bridge(spawn, str(link))
        pub = spawn("cmd_pub", "0.3", "0.0")
        watch = Watch(spawn)
        assert wait_until(lambda: watch.odom and watch.odom[-1].v > 0.25, 20), bridge.stderr()
        assert wait_until(lambda: watch.link() == "ok", 2)     # base/state comes at 10 Hz
        assert chassis.wait_for("motors on", 5, stream="stderr")
        pub.close()
    finally:
        if watch is not None:
            watch.close()
        if bridge is not None:
            bridge.close()
        chassis.close()
