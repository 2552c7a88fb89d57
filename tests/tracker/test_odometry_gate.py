"""A scan is placed only once the odometry has reached its stamp (services/tracker/odometry_gate.py)."""

from __future__ import annotations

import numpy as np

from dompi.msgs import Scan
from dompi.pose_history import PoseHistory
from services.tracker.odometry_gate import OdometryGate


def scan(stamp: float) -> Scan:
    return Scan(stamp=stamp, ranges=np.full(8, np.inf, np.float32))


def gate() -> OdometryGate:
    g = OdometryGate(PoseHistory(), max_extrapolation_s=0.02)
    g.on_odom(1.00, (0.0, 0.0, 0.0))
    return g


def test_a_scan_the_odometry_has_reached_goes_straight_on():
    g = gate()
    assert [s.stamp for s in g.on_scan(scan(0.99))] == [0.99]
    assert g.pending is None and g.waited == 0


def test_a_scan_ahead_of_the_odometry_waits_for_it_then_goes_on():
    g = gate()
    assert g.on_scan(scan(1.015)) == []                 # odometry is at 1.00: it waits
    assert g.on_odom(1.01, (0.01, 0.0, 0.0)) == []      # not there yet
    ready = g.on_odom(1.02, (0.02, 0.0, 0.0))           # now it is
    assert [s.stamp for s in ready] == [1.015] and g.pending is None
    assert g.waited == 1 and g.dropped == 0


def test_a_held_scan_is_let_through_with_a_little_guessing_or_dropped():
    g = gate()
    g.on_scan(scan(1.015))                              # 15 ms past the odometry
    ready = g.on_scan(scan(1.115))                      # the next one came first
    assert [s.stamp for s in ready] == [1.015]          # within 20 ms: placed, guessing 15 ms
    assert g.pending.stamp == 1.115                     # and the new one waits
    ready = g.on_scan(scan(1.215))                      # the odometry stopped at 1.00
    assert ready == [] and g.dropped == 1 and g.pending.stamp == 1.215


def test_before_any_odometry_nothing_is_held():
    """The service counts scans it cannot place at all (no odometry yet); holding them would
    only delay the count."""
    g = OdometryGate(PoseHistory(), max_extrapolation_s=0.02)
    assert [s.stamp for s in g.on_scan(scan(1.0))] == [1.0]
    assert g.pending is None
