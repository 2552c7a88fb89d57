"""Device revolutions into robot-frame scans: clockwise to counter-clockwise, the mounting, bins."""

from __future__ import annotations

import math

import numpy as np
import pytest

from services.lidar.params import LidarParams
from services.lidar.scan_builder import ScanBuilder
from services.lidar.stream import Revolution


def bearing_range(scan, i):
    return scan.angle_min + i * scan.angle_increment, float(scan.ranges[i])


def one_point(angle_deg: float, dist_mm: float, **mount) -> tuple[float, float]:
    rev = Revolution(np.array([angle_deg, (angle_deg + 180) % 360]), np.array([dist_mm, 0.0]), np.array([30, 0]))
    scan = ScanBuilder(LidarParams(beams=720, **mount)).build(rev, 1.0, 0.1)
    hit = np.flatnonzero(np.isfinite(scan.ranges))
    assert len(hit) == 1 and scan.intensities[hit[0]] == 30
    return bearing_range(scan, hit[0])


def test_clockwise_device_angles_become_counter_clockwise_bearings():
    b, r = one_point(90.0, 2000.0)                 # the device's 90° is the robot's right
    assert b == pytest.approx(-math.pi / 2, abs=0.5 * math.pi / 360) and r == pytest.approx(2.0)


def test_mounting_yaw_and_position_are_applied():
    # mounted backwards, 0.2 m behind the centre: a return 1 m along the device's 0° is 1.2 m behind
    b, r = one_point(0.0, 1000.0, mount_yaw_rad=math.pi, mount_x_m=-0.2)
    assert abs(abs(b) - math.pi) < 0.01 and r == pytest.approx(1.2, abs=1e-6)
    # 0.3 m to the left, a return 1 m to the device's left: 1.3 m to the left
    b, r = one_point(270.0, 1000.0, mount_y_m=0.3)
    assert b == pytest.approx(math.pi / 2, abs=0.01) and r == pytest.approx(1.3, abs=1e-6)


def test_invalid_and_out_of_range_returns_are_inf_and_the_nearest_return_wins_a_bin():
    rev = Revolution(np.array([10.0, 10.1, 50.0, 60.0]), np.array([3000.0, 2500.0, 0.0, 50.0]),
                     np.array([10, 20, 0, 40]))
    scan = ScanBuilder(LidarParams(beams=360)).build(rev, 1.0, 0.1)
    finite = np.flatnonzero(np.isfinite(scan.ranges))
    assert len(finite) == 1 and scan.ranges[finite[0]] == pytest.approx(2.5)
    assert scan.intensities[finite[0]] == 20
    assert not np.isnan(scan.ranges).any()


def test_auto_beams_follow_the_first_revolution():
    rev = Revolution(np.linspace(0, 359.55, 799), np.full(799, 1000.0), np.full(799, 47))
    b = ScanBuilder(LidarParams(beams=0))
    assert len(b.build(rev, 1.0, 0.1).ranges) == 800
    short = Revolution(rev.angle_deg[:790], rev.dist_mm[:790], rev.quality[:790])
    assert len(b.build(short, 1.1, 0.1).ranges) == 800          # kept, not re-sized per revolution


def drifting_revolution(theta0: float, ranges_at) -> Revolution:
    """799 samples over a revolution built into 800 beams: the motor's grid drifts against them."""
    angle = np.mod(theta0 + np.arange(799) * 360.0 / 799.44, 360.0)
    mm = np.nan_to_num(ranges_at(angle) * 1000.0, posinf=0.0)
    return Revolution(angle, mm, np.where(mm > 0, 47, 0))


def test_a_drifting_sample_grid_leaves_no_hole_in_a_wall():
    for theta0 in (0.0, 0.15, 0.3):
        scan = ScanBuilder(LidarParams(beams=800)).build(
            drifting_revolution(theta0, lambda a: np.full(len(a), 3.0)), 1.0, 0.1)
        assert np.isfinite(scan.ranges).all(), f"theta0 {theta0}: holes at {np.flatnonzero(~np.isfinite(scan.ranges))}"


def test_the_three_empty_beams_between_two_people_abreast_stay_empty():
    """Two people 8 m ahead with 0.19 m between them: three beams see nothing. Filling every empty
    beam next to a return took one of them when the grid fell just so (theta0 0.3 and 0.37)."""
    from sim.lidar import cast_rays

    people = np.array([[8.0, 0.355, 0.26], [8.0, -0.355, 0.26]])

    def ranges_at(angle):
        return cast_rays(0.0, 0.0, np.radians(-angle), np.zeros((0, 4)), people, np.zeros((0, 3)))[0]

    for theta0 in (0.0, 0.1, 0.2, 0.3, 0.37):
        scan = ScanBuilder(LidarParams(beams=800)).build(drifting_revolution(theta0, ranges_at), 1.0, 0.1)
        hits = np.flatnonzero(np.isfinite(scan.ranges))
        between = np.diff(hits) - 1
        assert sorted(between[between > 0]) == [3], f"theta0 {theta0}: gaps {between[between > 0]}"
