"""The safety layer inside the bridge's logic: every command frame is limited, a scan that
changes the verdict sends a frame at once, and the quick-stop bit goes with every limit."""

from __future__ import annotations

import can
import pytest

from dompi.safety import SafetyLayer, SafetyParams
from services.base_bridge.bridge import BaseBridge
from services.base_bridge.params import BaseBridgeParams
from services.base_bridge.protocol import ChassisProtocol

from safety_scenes import wall_scan

PROTO = ChassisProtocol()
DB = PROTO.db
WALL = 1000.0      # the scans' clock (time.time() in the service)


def command(msg: can.Message) -> tuple[float, float, int]:
    d = DB.decode_message(msg.arbitration_id, msg.data)
    return d["linear_velocity"], d["angular_velocity"], d["quick_stop"]


@pytest.fixture
def bridge() -> BaseBridge:
    b = BaseBridge(BaseBridgeParams(), PROTO, safety=SafetyLayer(SafetyParams()))
    b.set_bus_open(True)
    b.source_found()          # the planner's token is alive
    return b


def test_no_scan_means_zero_with_the_quick_stop_bit(bridge):
    bridge.on_cmd_vel(0.8, 0.0, now=10.0)
    assert command(bridge.command_frame(10.01, wall=WALL)) == (0.0, 0.0, 1)
    assert bridge.decision.action == "no_scan"


def test_a_clear_field_passes_the_command_and_a_wall_limits_it(bridge):
    bridge.on_cmd_vel(0.8, 0.0, now=10.0)
    assert bridge.on_scan(wall_scan(6.0, stamp=WALL), 10.0, wall=WALL) is not None  # was no_scan: sent
    assert command(bridge.command_frame(10.02, wall=WALL + 0.02)) == (pytest.approx(0.8), 0.0, 0)
    # the next scan shows a wall 0.6 m ahead: a frame goes out at once, slower, quick stop asked
    bridge.odometry.v = 0.8
    frame = bridge.on_scan(wall_scan(0.6, stamp=WALL + 0.1), 10.1, wall=WALL + 0.1)
    assert frame is not None
    v, w, quick = command(frame)
    # at 0.8 m/s, 0.2 m before the margin, the robot cannot stop in time: zero, quick stop
    assert (v, quick, bridge.decision.action) == (0.0, 1, "stop")
    # the same scene again changes nothing: no extra frame
    assert bridge.on_scan(wall_scan(0.6, stamp=WALL + 0.2), 10.2, wall=WALL + 0.2) is None
    # slower now (0.3 m/s): the protective field limits, and the warning field caps it lower still
    # (0.4 m/s); the robot is below that, so no quick stop is needed
    bridge.odometry.v = 0.3
    v, w, quick = command(bridge.command_frame(10.22, wall=WALL + 0.22))
    assert v == pytest.approx(0.4, abs=0.002) and quick == 0 and bridge.decision.action == "approach"


def test_stale_scans_stop_the_robot_at_the_period(bridge):
    bridge.on_cmd_vel(0.5, 0.0, now=10.0)
    bridge.on_scan(wall_scan(6.0, stamp=WALL), 10.0, wall=WALL)
    bridge.on_cmd_vel(0.5, 0.0, now=10.2)
    assert command(bridge.command_frame(10.25, wall=WALL + 0.25))[0] == pytest.approx(0.5)
    assert command(bridge.command_frame(10.31, wall=WALL + 0.31)) == (0.0, 0.0, 1)


def test_the_scan_is_placed_where_the_odometry_says_the_robot_was(bridge):
    """The robot drove 0.5 m since the scan that saw a wall 1.2 m ahead: it is 0.7 m away now."""
    bridge.poses.add(WALL - 0.1, (0.0, 0.0, 0.0))
    bridge.poses.add(WALL, (0.0, 0.0, 0.0))
    bridge.odometry.x = 0.5
    bridge.poses.add(WALL + 0.1, (0.5, 0.0, 0.0))
    bridge.on_cmd_vel(1.0, 0.0, now=10.0)
    bridge.on_scan(wall_scan(1.2, stamp=WALL), 10.1, wall=WALL + 0.1)
    here = SafetyLayer(SafetyParams())
    here.on_scan(wall_scan(0.7, stamp=WALL), (0.0, 0.0, 0.0))
    expected = here.limit(1.0, 0.0, WALL + 0.1, (0.0, 0.0, 0.0))
    assert bridge.decision.free_time_s == pytest.approx(expected.free_time_s, abs=0.01)
    assert bridge.decision.v == pytest.approx(expected.v, abs=0.01)
