"""Static structure is never a moving person while the robot drives and turns past it.

A revolution takes 0.1 s; at 0.8 m/s and 1.5 rad/s the robot moves 8 cm and turns 8.6° within
one, so a scan placed with a single pose bends the walls, boxes and pillars differently every
revolution and the tracker sees them move (the live stack's phantom people). With each beam's own
pose (dompi.deskew) they stand still. Lockstep here: scans swept beam by beam from the exact
trajectory, odometry at 50 Hz; tests/integration/test_static_live.py does it with the real stack.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from dompi.deskew import deskew
from dompi.pose_history import PoseHistory
from services.tracker.tracker import Tracker, load_params
from sim.lidar import swept_scan
from sim.scenario import load as load_scenario
from sim.world import StaticWorld

V, W = 0.8, 1.5
SWING_S = 1.2          # turn left, then right, for this long: heading swings ±0.9 rad


SLALOM = Path(__file__).parents[1] / "data" / "slalom.yaml"


def slalom_world() -> StaticWorld:
    return load_scenario(str(SLALOM)).episode(0, np.random.default_rng(0)).static


def slalom(duration_s: float, dt: float = 0.001) -> tuple[np.ndarray, np.ndarray]:
    """Times and poses of the robot weaving forward: ω = +W for SWING_S/2, then ∓W by turns."""
    t = np.arange(0.0, duration_s + dt, dt)
    phase = np.floor((t + SWING_S / 2) / SWING_S).astype(int)
    w = np.where(phase % 2 == 0, W, -W)
    th = np.concatenate(([0.0], np.cumsum(w[:-1]) * dt))
    x = np.concatenate(([0.0], np.cumsum(V * np.cos(th[:-1])) * dt))
    y = np.concatenate(([0.0], np.cumsum(V * np.sin(th[:-1])) * dt))
    return t, np.column_stack([x, y, th])


def moving_confirmed(use_deskew: bool, duration_s: float = 12.0, odometry_lag_s: float = 0.0,
                     params=None) -> tuple[int, int, int]:
    """(confirmed tracks faster than 0.2 m/s ever reported past the first 1.5 s, scans,
    confirmed reports past the first 2 s not said to be structure) over the slalom, with the
    odometry ``odometry_lag_s`` late (its pose stamped s is where the robot was at s - lag)."""
    world = slalom_world()
    t, poses = slalom(duration_s)

    def pose_at(s):
        i = min(max(int(round(s / 0.001)), 0), len(t) - 1)
        return poses[i]

    history = PoseHistory()
    tracker = Tracker(params)
    moving: set[int] = set()
    scans = not_structure = 0
    for stamp in np.arange(0.1, duration_s, 0.1):
        for s in np.arange(max(stamp - 0.3, 0.0), stamp + 1e-9, 0.02):   # odometry at 50 Hz
            history.add(round(float(s), 6), tuple(pose_at(s - odometry_lag_s)))
        scan = swept_scan(pose_at, float(stamp), world)
        if use_deskew:
            scan, pose = deskew(scan, history)
        else:
            pose = history.at(scan.stamp)
        scans += 1
        for tr in tracker.update(scan, pose, scan.stamp):
            # (the free-space memory judges nothing in its first 1.2 s: the robot here drives
            # from the first scan, where the live stack's stood while the services started)
            if tr.confirmed and math.hypot(tr.vx, tr.vy) > 0.2 and stamp > 1.5:
                moving.add(tr.id)
            not_structure += tr.confirmed and stamp > 2.0 and not tr.structure
    return len(moving), scans, not_structure


def test_the_slalom_passes_static_structure_at_full_speed_and_turn_rate():
    t, poses = slalom(12.0)
    speed = np.hypot(*np.diff(poses[:, :2], axis=0).T) / np.diff(t)
    turn = np.abs(np.diff(poses[:, 2])) / np.diff(t)
    assert abs(np.median(speed) - V) < 0.01 and abs(np.median(turn) - W) < 0.01
    assert poses[-1, 0] > 8.0                                   # it goes past the objects
    assert np.abs(poses[:, 1]).max() < 1.6                      # and stays clear of them


def test_no_confirmed_moving_track_on_static_structure_with_de_skew():
    moving, scans, not_structure = moving_confirmed(use_deskew=True)
    assert scans >= 110
    assert moving == 0
    assert not_structure == 0     # the pillars and boxes it follows are said to be structure


def test_without_de_skew_the_same_drive_makes_phantom_movers():
    """The failure the de-skew removes (so the test above can fail)."""
    moving, _, _ = moving_confirmed(use_deskew=False)
    assert moving >= 1


def test_with_the_odometry_20_ms_late_static_structure_still_stands():
    """At 1.5 rad/s, 20 ms of odometry lag turns every scan 1.7° off, one way in a left turn and
    the other in a right: a face seen at a grazing angle, or a box's corner, lands where a scan
    of the other turn saw through. Seen free only when every beam within the angle the two
    turns allow passes it, it stands; with a fixed two beams (0.9°) a box's corner walked."""
    moving, _, _ = moving_confirmed(use_deskew=True, odometry_lag_s=0.02)
    assert moving == 0
    p = load_params()
    fixed = dataclasses.replace(p, static_evidence=dataclasses.replace(p.static_evidence,
                                                                       timing_error_s=0.0))
    assert moving_confirmed(use_deskew=True, odometry_lag_s=0.02, params=fixed)[0] >= 1
