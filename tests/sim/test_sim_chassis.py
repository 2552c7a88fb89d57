"""The simulated chassis: the firmware core (ctypes) on the wheel model, behind an SLCAN adapter."""

from __future__ import annotations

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
