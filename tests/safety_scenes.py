"""Scans of constructed scenes for the safety layer's tests (robot frame, 800 beams)."""

from __future__ import annotations

import math

import numpy as np

from dompi.msgs import Scan

N = 800
INC = 2 * math.pi / N
ANGLES = -math.pi + INC * np.arange(N)


def scan_of_points(xs, ys, stamp=100.0, fill=np.inf) -> Scan:
    """A scan (robot frame) whose beams hit the given points; every other beam is ``fill``."""
    r = np.full(N, fill, dtype=np.float64)
    for x, y in zip(xs, ys):
        i = int(round((math.atan2(y, x) + math.pi) / INC)) % N
        r[i] = min(r[i], math.hypot(x, y))
    return Scan(stamp=stamp, ranges=r.astype(np.float32), angle_min=-math.pi, angle_increment=INC)


def wall_scan(x_wall: float, stamp=100.0) -> Scan:
    """A wall across the robot's way at x = x_wall, and a far room all round."""
    c = np.cos(ANGLES)
    r = np.full(N, 6.0)
    ahead = c > 1e-3
    r[ahead] = np.minimum(x_wall / c[ahead], 6.0)
    return Scan(stamp=stamp, ranges=r.astype(np.float32), angle_min=-math.pi, angle_increment=INC)
