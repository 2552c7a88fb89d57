"""De-skew: a scan swept while the robot drives and turns, re-expressed from one pose, matches
the scan that pose would have taken at one instant; one taken at an instant is left alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dompi.deskew import beam_times, deskew, deskewed_beam_times
from dompi.msgs import Scan
from dompi.pose_history import PoseHistory
from sim.lidar import cast_rays

N = 800
INC = 2 * math.pi / N
BOXES = np.array([[3.0, -1.0, 3.0, 1.0], [3.0, 1.0, 3.6, 1.0], [-2.0, 2.5, 2.0, 2.5],
                  [-2.0, -2.5, 2.0, -2.5]])
PILLARS = np.array([[1.5, -1.5, 0.2], [-1.0, 1.0, 0.15]])


def motion(t, v=0.8, w=1.5):
    """Pose at time t of a robot on an arc (exact unicycle), from the origin at t = 0."""
    th = w * t
    return np.array([v / w * math.sin(th), v / w * (1 - math.cos(th)), th])


def swept_scan(stamp, scan_time=0.1, first=400, w=1.5, boxes=BOXES, circles=PILLARS):
    """Beam k-th in time is index (first - k) mod N (a clockwise head), each cast at its pose."""
    scan = Scan(stamp=stamp, ranges=np.zeros(N, np.float32), scan_time=scan_time,
                time_increment=-scan_time / N, first_beam=first)
    times = beam_times(scan)
    ranges = np.empty(N)
    for i in range(N):
        x, y, th = motion(times[i], w=w)
        d, _ = cast_rays(x, y, np.array([-math.pi + i * INC + th]), boxes, circles, np.zeros((0, 3)))
        ranges[i] = d[0]
    return Scan(stamp=stamp, ranges=ranges.astype(np.float32), scan_time=scan_time,
                time_increment=-scan_time / N, first_beam=first)


def instant_scan(pose):
    d, _ = cast_rays(pose[0], pose[1], -math.pi + np.arange(N) * INC + pose[2], BOXES, PILLARS,
                     np.zeros((0, 3)))
    return d


def history(t_end, w=1.5):
    h = PoseHistory()
    for t in np.arange(0.0, t_end + 1e-9, 0.02):          # 50 Hz odometry
        h.add(float(t), tuple(motion(t, w=w)))
    return h


def endpoints(ranges, pose):
    ok = np.isfinite(ranges)
    a = -math.pi + np.flatnonzero(ok) * INC + pose[2]
    return np.column_stack([pose[0] + ranges[ok] * np.cos(a), pose[1] + ranges[ok] * np.sin(a)])


def misplacement(points, truth_points):
    """Each point's distance to the nearest true surface point (m)."""
    d = np.hypot(points[:, None, 0] - truth_points[None, :, 0], points[:, None, 1] - truth_points[None, :, 1])
    return d.min(1)


def test_beam_times_run_backwards_round_the_circle_from_the_first_beam():
    scan = Scan(stamp=10.0, ranges=np.ones(8, np.float32), scan_time=0.08, time_increment=-0.01,
                first_beam=2)
    t = beam_times(scan)
    assert t[2] == pytest.approx(10.0 - 0.07)          # first measured
    assert t[1] == pytest.approx(10.0 - 0.06)
    assert t[3] == pytest.approx(10.0)                 # last measured: the stamp
    forward = Scan(stamp=10.0, ranges=np.ones(8, np.float32), time_increment=0.01, first_beam=2)
    assert beam_times(forward)[1] == pytest.approx(10.0)


def test_the_deskewed_beams_take_the_times_of_the_raw_beams_at_their_bearings():
    # a head that starts at index 400 (bearing 0) and turns clockwise: straight ahead was
    # measured first, a revolution before the stamp; just left of it last
    raw = Scan(stamp=10.0, ranges=np.ones(N, np.float32), scan_time=0.1, time_increment=-0.1 / N,
               first_beam=400)
    times = deskewed_beam_times(raw, N)
    np.testing.assert_array_equal(times, beam_times(raw))     # the same layout: the same times
    assert times[400] == pytest.approx(10.0 - 0.1 * (N - 1) / N)
    assert times[401] == pytest.approx(10.0)
    # a raw scan whose first angle is not -π, copied into half as many beams: bearing by bearing
    shifted = Scan(stamp=10.0, ranges=np.ones(N, np.float32), angle_min=-math.pi + 10 * INC,
                   scan_time=0.1, time_increment=-0.1 / N, first_beam=0)
    half = deskewed_beam_times(shifted, N // 2)
    raw_times = beam_times(shifted)
    for k in (0, 5, 100, 399):
        nearest = int(round((-math.pi + k * 2 * INC - shifted.angle_min) / INC)) % N
        assert half[k] == raw_times[nearest]
    assert deskewed_beam_times(Scan(stamp=1.0, ranges=np.ones(N, np.float32)), N) is None
    flat = Scan(stamp=1.0, ranges=np.ones(N, np.float32), angle_increment=0.0, time_increment=1e-4)
    assert deskewed_beam_times(flat, N) is None      # no bearings to match beams by


def test_a_scan_taken_at_one_instant_is_left_alone():
    h = history(1.0)
    scan = Scan(stamp=0.5, ranges=instant_scan(motion(0.5)).astype(np.float32))
    out, pose = deskew(scan, h)
    assert out is scan
    np.testing.assert_allclose(pose, motion(0.5), atol=1e-3)


def test_deskewed_points_lie_on_the_structure_where_one_pose_bends_them():
    stamp = 1.0
    scan = swept_scan(stamp)
    h = history(stamp + 0.05)
    pose = motion(stamp)
    truth = endpoints(instant_scan(pose), pose)
    naive = misplacement(endpoints(scan.ranges.astype(float), pose), truth)
    out, at = deskew(scan, h)
    np.testing.assert_allclose(at, pose, atol=1e-3)
    fixed = misplacement(endpoints(out.ranges.astype(float), pose), truth)
    assert np.percentile(naive, 95) > 0.2          # the skew is real: tens of centimetres
    assert np.percentile(fixed, 95) < 0.03         # de-skewed: within a beam's quantisation
    assert fixed.max() < 0.1
    # and it loses (almost) no returns: holes would read as dropouts to the tracker
    assert np.isfinite(out.ranges).sum() >= 0.97 * np.isfinite(scan.ranges).sum()


def test_without_odometry_the_scan_is_kept_and_no_pose_given():
    scan = swept_scan(1.0)
    out, pose = deskew(scan, PoseHistory())
    assert pose is None and out is scan


def test_the_gap_between_two_people_abreast_survives_the_de_skew_of_a_turning_robot():
    """Two people 8 m ahead, 0.19 m apart (three beams of nothing between them): the de-skewed
    scan keeps the three empty beams, so the tracker can split them (more than two missing).
    Filling every empty beam next to a return ate one of them at each binning."""
    for stamp in (0.3, 1.0, 1.37):
        pose = motion(stamp, w=0.5)
        ahead = pose[:2] + 8.0 * np.array([math.cos(pose[2]), math.sin(pose[2])])
        side = 0.355 * np.array([-math.sin(pose[2]), math.cos(pose[2])])
        people = np.array([[*(ahead + side), 0.26], [*(ahead - side), 0.26]])
        scan = swept_scan(stamp, first=200, w=0.5, boxes=np.zeros((0, 4)), circles=people)   # seam aside
        out, _ = deskew(scan, history(stamp + 0.05, w=0.5))
        hits = np.flatnonzero(np.isfinite(out.ranges))
        between = np.diff(hits) - 1
        assert sorted(between[between > 0]) == [3], f"at {stamp} s the gaps are {between[between > 0]}"
