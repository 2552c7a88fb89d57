"""The bridge's logic on frames and clock readings alone: commands, staleness, feedback, link."""

from __future__ import annotations

import can
import pytest

from services.base_bridge.bridge import CAN_ERR_BUSOFF, CAN_ERR_CRTL, BaseBridge
from services.base_bridge.params import BaseBridgeParams
from services.base_bridge.protocol import ChassisProtocol, fault_names

PROTO = ChassisProtocol()
DB = PROTO.db


def frame(name: str, **signals) -> can.Message:
    m = DB.get_message_by_name(name)
    full = {s.name: 0 for s in m.signals} | signals
    return can.Message(arbitration_id=m.frame_id, data=m.encode(full), is_extended_id=False, timestamp=100.0)


def decoded_command(msg: can.Message) -> tuple[float, float, int]:
    d = DB.decode_message(msg.arbitration_id, msg.data)
    return d["linear_velocity"], d["angular_velocity"], d["counter"]


@pytest.fixture
def bridge() -> BaseBridge:
    b = BaseBridge(BaseBridgeParams(), PROTO)
    b.set_bus_open(True)
    b.source_found()          # the planner's token is alive
    return b


def test_command_is_clamped_to_the_limits(bridge):
    bridge.on_cmd_vel(3.0, -9.0, now=10.0)
    v, w, _ = decoded_command(bridge.command_frame(10.01))
    assert (v, w) == pytest.approx((1.0, -1.5))
    bridge.on_cmd_vel(-2.0, 0.4, now=10.02)
    v, w, _ = decoded_command(bridge.command_frame(10.03))
    assert (v, w) == pytest.approx((-0.5, 0.4))


def test_stale_cmd_vel_becomes_zero_after_the_timeout(bridge):
    bridge.on_cmd_vel(0.6, 0.2, now=10.0)
    assert decoded_command(bridge.command_frame(10.24))[:2] == pytest.approx((0.6, 0.2))
    assert decoded_command(bridge.command_frame(10.26))[:2] == (0.0, 0.0)
    assert bridge.counters.stale_commands == 1


def test_rolling_counter_wraps(bridge):
    counters = [decoded_command(bridge.command_frame(0.0))[2] for _ in range(300)]
    assert counters[:3] == [0, 1, 2] and counters[255] == 255 and counters[256] == 0


def test_startup_takes_can_control_and_never_releases_the_estop(bridge):
    mode, clear = bridge.startup_frames(0.0)
    assert DB.decode_message(mode.arbitration_id, mode.data, decode_choices=False)["control_mode"] == 1
    assert DB.decode_message(clear.arbitration_id, clear.data) == {"clear_faults": 1, "release_estop": 0}


def test_standby_report_triggers_a_mode_request_at_most_every_retry(bridge):
    bridge.startup_frames(0.0)
    bridge.on_frame(frame("SystemState", control_mode=0, battery_voltage=24.0), now=0.1)
    assert bridge.maintenance_frames(0.2) == []           # asked 0.2 s ago
    assert len(bridge.maintenance_frames(0.6)) == 2
    assert bridge.maintenance_frames(0.7) == []
    bridge.on_frame(frame("SystemState", control_mode=1, battery_voltage=24.0), now=0.8)
    assert bridge.maintenance_frames(2.0) == []


def test_feedback_becomes_odometry_and_state(bridge):
    bridge.on_frame(frame("SystemState", control_mode=1, battery_voltage=24.3, fault_imu=1, fault_can_rx=1), 1.0)
    bridge.on_frame(frame("WheelOdometry", left_travel=0.0, right_travel=0.0), 1.0)
    bridge.on_frame(frame("MotionState", linear_velocity=0.5, angular_velocity=0.0), 1.01)
    odom = bridge.on_frame(frame("WheelOdometry", left_travel=0.1, right_travel=0.1), 1.02)
    assert odom is not None and odom.x == pytest.approx(0.1) and odom.v == pytest.approx(0.5)
    st = bridge.base_state(1.03)
    assert st.can_link == "ok" and st.control_mode == "can" and st.battery_v == pytest.approx(24.3)
    assert st.fault_bits == (1 << 4) | (1 << 5)
    assert bridge.base_state(1.3).can_link == "silent"     # 0.2 s without feedback


def test_the_board_faults_of_the_boot_reach_the_state_by_name(bridge):
    # firmware/core/faults.h: FAULT_CLOCK bit 7 (DBC bit 39), FAULT_CAN_INIT bit 8 (DBC bit 48)
    bridge.on_frame(frame("SystemState", control_mode=1, battery_voltage=24.0, fault_clock=1,
                          fault_can_init=1), 1.0)
    st = bridge.base_state(1.01)
    assert st.fault_bits == (1 << 7) | (1 << 8)
    assert fault_names(st.fault_bits) == ["clock", "can_init"]


def test_error_frames_mark_the_link_and_bus_off_asks_for_a_reopen(bridge):
    bridge.on_frame(frame("MotionState"), 1.0)
    passive = can.Message(arbitration_id=CAN_ERR_CRTL, is_error_frame=True, data=bytes([0, 0x10, 0, 0, 0, 0, 0, 0]))
    bridge.on_frame(passive, 1.05)
    assert bridge.link(1.06) == "error_passive" and not bridge.bus_needs_reopen()
    bridge.on_frame(can.Message(arbitration_id=CAN_ERR_BUSOFF, is_error_frame=True, data=bytes(8)), 1.1)
    assert bridge.link(1.1) == "bus_off" and bridge.bus_needs_reopen()
    assert bridge.counters.error_frames == 2 and bridge.counters.bus_off_events == 1
    bridge.set_bus_open(False)
    assert bridge.link(1.2) == "down"
    bridge.set_bus_open(True)
    bridge.on_frame(frame("MotionState"), 1.3)
    assert bridge.link(1.3) == "ok"


def test_malformed_and_foreign_frames_are_counted_not_raised(bridge):
    short = can.Message(arbitration_id=0x221, data=b"\x00\x01", is_extended_id=False)
    bad_enum = can.Message(arbitration_id=0x211, data=bytes([7, 0, 0, 0, 0, 0, 0, 0]), is_extended_id=False)
    foreign = can.Message(arbitration_id=0x555, data=b"\x01", is_extended_id=False)
    for m in (short, bad_enum, foreign):
        assert bridge.on_frame(m, 1.0) is None
    assert bridge.counters.rx_malformed == 2 and bridge.counters.rx_foreign == 1
    assert "3 data bytes" not in bridge.counters.last_error  # names the real length
    assert bridge.base_state(1.0).rx_errors == 2


def test_cmd_vel_counts_only_while_its_source_is_alive():
    b = BaseBridge(BaseBridgeParams(), PROTO)        # cmd_source: planner
    b.set_bus_open(True)
    assert not b.on_cmd_vel(0.5, 0.0, now=10.0)      # no planner token seen yet: not a command
    assert b.counters.cmd_without_source == 1
    assert decoded_command(b.command_frame(10.01))[:2] == (0.0, 0.0)
    b.source_found()
    assert b.on_cmd_vel(0.5, 0.0, now=10.1)
    assert decoded_command(b.command_frame(10.11))[:2] == pytest.approx((0.5, 0.0))
    b.source_lost()                                  # the planner died: its commands stop counting
    assert not b.on_cmd_vel(0.5, 0.0, now=10.2)
    assert b.counters.cmd_without_source == 2 and b.counters.source_losses == 1


def test_no_configured_source_takes_anyone_s_cmd_vel():
    b = BaseBridge(BaseBridgeParams(cmd_source=""), PROTO)
    assert b.on_cmd_vel(0.5, 0.0, now=10.0)
    b.source_lost()
    assert b.on_cmd_vel(0.5, 0.0, now=10.1) and b.counters.cmd_without_source == 0
