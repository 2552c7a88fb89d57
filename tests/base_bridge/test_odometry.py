"""Wheel travel to pose: int32 wrap, IMU heading, restarts."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from services.base_bridge.odometry import WheelOdometry, wrap_int32_delta

I32 = st.integers(-(2**31), 2**31 - 1)


@given(I32, st.integers(-100_000, 100_000))
def test_int32_delta_survives_the_wrap(old, step):
    new = (old + step + 2**31) % 2**32 - 2**31      # what an int32 counter would read
    assert wrap_int32_delta(new, old) == step


def test_straight_then_turn_with_wheels_only():
    o = WheelOdometry(track_width_m=0.5, max_step_m=0.5, imu_timeout_s=0.1)
    o.on_travel(2**31 - 500, 2**31 - 500, 0.0)      # starts near the wrap
    for k in range(1, 11):                            # 10 x 100 mm straight, crossing the wrap
        o.on_travel(2**31 - 500 + 100 * k - (2**32 if 100 * k > 499 else 0),
                    2**31 - 500 + 100 * k - (2**32 if 100 * k > 499 else 0), 0.02 * k)
    assert (o.x, o.y, o.theta) == pytest.approx((1.0, 0.0, 0.0), abs=1e-9)
    base_l, base_r = 2**31 - 500 + 1000 - 2**32, 2**31 - 500 + 1000 - 2**32
    quarter = math.pi / 2 * 0.25                     # a quarter turn on the spot: ±r·θ per side
    o.on_travel(base_l - round(quarter * 1000), base_r + round(quarter * 1000), 0.3)
    assert o.theta == pytest.approx(math.pi / 2, abs=2e-3)
    assert (o.x, o.y) == pytest.approx((1.0, 0.0), abs=1e-3)


def test_imu_yaw_wins_over_slipping_wheels():
    o = WheelOdometry(track_width_m=0.5, max_step_m=0.5, imu_timeout_s=0.1)
    o.on_imu(0.0, 0.0, True, 0.0)
    o.on_travel(0, 0, 0.0)
    o.on_imu(0.1, 1.0, True, 0.02)
    o.on_travel(0, 200, 0.02)                         # wheels claim 0.4 rad; the gyro saw 0.1
    assert o.theta == pytest.approx(0.1)
    o.on_imu(0.2, 1.0, False, 0.04)                   # gyro lost: the wheels take over
    o.on_travel(0, 300, 0.2)
    assert o.theta == pytest.approx(0.1 + 0.2)


def test_a_travel_jump_is_a_chassis_restart_not_a_teleport():
    o = WheelOdometry(track_width_m=0.5, max_step_m=0.5, imu_timeout_s=0.1)
    o.on_travel(5000, 5000, 0.0)
    o.on_travel(5100, 5100, 0.02)
    assert o.on_travel(0, 0, 0.04) is False           # the chassis rebooted: travel back to 0
    o.on_travel(100, 100, 0.06)
    assert o.x == pytest.approx(0.2) and o.resets == 1


def test_a_checkpoint_continues_the_odom_frame_across_a_restart():
    a = WheelOdometry(track_width_m=0.5, max_step_m=0.5, imu_timeout_s=0.1)
    a.on_travel(1000, 1000, 0.0)
    for k in range(1, 6):
        a.on_travel(1000 + 100 * k, 1000 + 100 * k, 0.02 * k)     # 0.5 m straight
    state = a.checkpoint()
    b = WheelOdometry(track_width_m=0.5, max_step_m=0.5, imu_timeout_s=0.1)
    b.resume(state)
    assert b.on_travel(1500 + 800, 1500 + 800, 1.0) is True       # 0.8 m more while it was down
    assert (b.x, b.y) == pytest.approx((1.3, 0.0)) and "continued" in b.resumed
    b.on_travel(2400, 2400, 1.02)
    assert b.x == pytest.approx(1.4)


def test_a_checkpoint_after_a_chassis_restart_keeps_the_pose():
    a = WheelOdometry(track_width_m=0.5, max_step_m=0.5, imu_timeout_s=0.1)
    a.on_travel(0, 0, 0.0)
    a.on_travel(400, 400, 0.02)
    b = WheelOdometry(track_width_m=0.5, max_step_m=0.5, imu_timeout_s=0.1)
    b.resume(dict(a.checkpoint(), left_mm=900_000, right_mm=900_000))   # counters from another life
    assert b.on_travel(3, 3, 1.0) is False and b.x == pytest.approx(0.4)
    b.on_travel(103, 103, 1.02)
    assert b.x == pytest.approx(0.5) and "afresh" in b.resumed


def test_checkpoint_files(tmp_path):
    import json
    import time as _time

    from services.base_bridge import checkpoint

    path = tmp_path / "odom.json"
    assert checkpoint.load(path, 60) is None
    checkpoint.save(path, {"x": 1.0, "y": 2.0, "theta": 0.5, "left_mm": 10, "right_mm": 20, "imu_yaw": None})
    assert checkpoint.load(path, 60)["y"] == 2.0
    old = json.loads(path.read_text())
    path.write_text(json.dumps(dict(old, time=_time.time() - 120)))
    assert checkpoint.load(path, 60) is None                  # too old to trust
    path.write_text("{not json")
    with pytest.raises(checkpoint.CheckpointError, match="unreadable"):
        checkpoint.load(path, 60)
