"""The simulated chassis: the firmware core (ctypes) on the wheel model, behind an SLCAN adapter."""

from __future__ import annotations

import dataclasses
import time

import can
import pytest

from services.base_bridge.protocol import ChassisProtocol
from sim.devices.chassis import SimulatedChassis
from sim.devices.slcan_adapter import format_frame, parse_frame

PROTO = ChassisProtocol()


def send(chassis: SimulatedChassis, msg: can.Message) -> None:
    chassis._on_frame(msg.arbitration_id, bytes(msg.data))


@pytest.fixture
def chassis():
    c = SimulatedChassis()
    yield c
    c.close()


def test_core_drives_the_wheels_and_its_watchdog_stops_them(chassis):
    send(chassis, PROTO.control_mode_request("can"))
    for k in range(50):                                   # 1 s of commands at 50 Hz
        send(chassis, PROTO.motion_command(0.5, 0.0, k))
        chassis.step(20)
    v, w = chassis.body_velocity()
    assert v == pytest.approx(0.5, abs=0.02) and w == pytest.approx(0.0, abs=0.02)
    chassis.step(470)                                     # 490 ms since the last command
    assert chassis.status()["motors_enabled"] == 1
    chassis.step(11)                                      # 501 ms
    assert chassis.status()["motors_enabled"] == 0
    chassis.step(200)
    assert abs(chassis.body_velocity()[0]) < 0.01
    assert chassis.status()["faults"] & 1                 # command timeout reported


def test_standby_ignores_commands(chassis):
    for k in range(20):
        send(chassis, PROTO.motion_command(0.5, 0.0, k))
        chassis.step(20)
    assert chassis.body_velocity() == (0.0, 0.0)
    assert chassis.status()["rx_rejected"] == 20


def test_slcan_frame_lines_round_trip_and_reject_garbage():
    assert parse_frame("t1118" + "01F4FF0600000003") == (0x111, bytes.fromhex("01f4ff0600000003"))
    assert format_frame(0x221, b"\x01\x02") == b"t221201 02\r".replace(b" ", b"")
    for bad in ("t11", "t1119" + "00" * 9, "t1112" + "0", "tXYZ100"):
        with pytest.raises(ValueError):
            parse_frame(bad)


def test_python_can_slcan_over_tcp_talks_to_the_core(chassis):
    url = chassis.serve_tcp()
    chassis.start()
    bus = can.Bus(interface="slcan", channel=url, bitrate=500_000, sleep_after_open=0)
    try:
        bus.send(PROTO.control_mode_request("can"))
        seen: dict[int, object] = {}
        deadline = time.monotonic() + 1.5
        k = 0
        while time.monotonic() < deadline:
            bus.send(PROTO.motion_command(0.4, 0.2, k))
            k += 1
            end = time.monotonic() + 0.02
            while time.monotonic() < end:
                msg = bus.recv(0.005)
                if msg is not None:
                    seen[msg.arbitration_id] = PROTO.decode(msg)
        assert set(seen) == set(PROTO.feedback_ids)
        state = seen[0x211]
        assert state.control_mode == "can" and state.vehicle_state == "normal"
        assert seen[0x221].v == pytest.approx(0.4, abs=0.03)
        assert seen[0x321].yaw_rate == pytest.approx(0.2, abs=0.03)
        bus._write("t11")                                 # a garbage line through the adapter
        time.sleep(0.1)
        assert chassis.adapter.counters["bad_lines"] >= 1
        assert chassis.status()["rx_malformed"] == 0      # never reached the core
    finally:
        bus.shutdown()


def test_the_body_is_where_the_wheels_put_it_and_remembers_where_it_was(chassis):
    """The world's robot moves by the wheels' own travel, tick by tick, not by a velocity
    sampled at the world's step: a world step that comes late (a busy host) loses no motion."""
    send(chassis, PROTO.control_mode_request("can"))
    for k in range(50):                                   # 1 s of turning at 0.5 m/s, 1 rad/s
        send(chassis, PROTO.motion_command(0.5, 1.0, k))
        chassis.step(20)
    x, y, th = chassis.body_pose()
    assert 0.3 < th < 1.0 and 0.3 < x < 0.5 and 0.05 < y < 0.3, (x, y, th)
    t = [p[0] for p in chassis.pose_trace]
    assert len(t) == 1000 and t[-1] - t[0] == pytest.approx(0.999)
    # half a second ago it was half-way round (interpolated in the trace), a few ms on it is
    # further along at its velocity
    half = chassis.body_pose_at([t[-1] - 0.5])[0]
    assert half == pytest.approx(chassis.pose_trace[499][1:], abs=1e-9)
    ahead = chassis.body_pose_at([t[-1] + 0.01])[0]
    v, w = chassis.body_velocity()
    assert ahead[2] == pytest.approx(th + 0.01 * w, abs=1e-6)


def test_a_beam_measured_late_sees_the_world_from_where_the_robot_was_then():
    """The lidar emulator's thread may get to a beam 30 ms after the head took it; the beam
    must be cast from the body's pose at its own time, or a turning robot sees the walls
    swing (and a tracker sees them walk)."""
    import math

    import numpy as np

    from sim.config import load_config
    from sim.realtime import RealTimeWorld, WorldLidar
    from sim.scenario import load as load_scenario

    chassis = SimulatedChassis()
    try:
        episode = load_scenario("static").draw(0, 0)
        cfg = load_config()
        rt = RealTimeWorld(episode, cfg.robot, chassis, hold_until_goal=False)
        lidar = WorldLidar(rt, dataclasses.replace(cfg.lidar, noise_fraction=0.0, dropout_probability=0.0), 0)
        # the body turned in place at 1.5 rad/s over the last second
        now = time.time()
        for k in range(1000):
            chassis.pose_trace.append((now - 1.0 + k / 1000, 0.0, 0.0, 1.5 * k / 1000))
        angles = np.linspace(-math.pi, math.pi, 64, endpoint=False)
        last_t, last_th = chassis.pose_trace[-1][0], chassis.pose_trace[-1][3]
        late = lidar.ranges(angles, np.full(64, now - 0.5))   # taken 0.5 s ago: θ was 0.75
        same_rays = lidar.ranges(angles + 0.75 - last_th, np.full(64, last_t))
        assert np.allclose(late, same_rays, atol=1e-6)
        assert not np.allclose(late, lidar.ranges(angles, np.full(64, last_t)), atol=0.05)
    finally:
        chassis.close()
