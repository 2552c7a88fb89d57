"""A device revolution to a Scan in the robot frame.

The RPLIDAR measures clockwise from its own 0°; the robot frame is counter-clockwise. Each point
is placed with the mounting yaw and position, then binned by its robot-frame bearing into evenly
spaced beams (the nearest return wins a bin). The device's sample grid drifts against the beams
(the motor is never exactly at its rate), which leaves a bin empty where two samples straddle it;
such a bin takes the nearer sample within 3/4 of a beam spacing. A bin with no sample that close
(a real dropout) is +inf."""

from __future__ import annotations

import math

import numpy as np

from dompi.msgs import Scan

from .params import LidarParams
from .stream import Revolution


class ScanBuilder:
    def __init__(self, p: LidarParams):
        self.p = p
        self.beams = p.beams or 0         # 0: the first revolution's size, then kept

    def build(self, rev: Revolution, stamp: float, scan_time: float) -> Scan:
        p = self.p
        if not self.beams:
            self.beams = max(8, int(round(len(rev.angle_deg) / 10.0)) * 10)
        n = self.beams
        ok = (rev.dist_mm > 0) & (rev.dist_mm >= p.range_min_m * 1000.0) & (rev.dist_mm <= p.range_max_m * 1000.0)
        r = rev.dist_mm[ok] / 1000.0
        phi = p.mount_yaw_rad - np.radians(rev.angle_deg[ok])
        x = p.mount_x_m + r * np.cos(phi)
        y = p.mount_y_m + r * np.sin(phi)
        rho = np.hypot(x, y)
        bearing = np.arctan2(y, x)
        inc = 2.0 * math.pi / n
        f = (bearing + math.pi) / inc
        primary = np.floor(f + 0.5).astype(np.int64)
        idx = primary % n
        ranges = np.full(n, np.inf)
        np.minimum.at(ranges, idx, rho)
        # the other neighbouring bin of each sample, if it is empty and the sample close enough
        other = np.where(f >= primary, primary + 1, primary - 1)
        near = np.abs(f - other) <= 0.75
        fill = np.full(n, np.inf)
        np.minimum.at(fill, other[near] % n, rho[near])
        ranges = np.where(np.isinf(ranges), fill, ranges)
        intensities = np.zeros(n, np.float32)
        hit = np.isfinite(ranges)
        if hit.any():
            # the intensity of the point that won each bin
            order = np.lexsort((rho, idx))
            first = order[np.concatenate(([True], idx[order][1:] != idx[order][:-1]))]
            intensities[idx[first]] = rev.quality[ok][first]
        return Scan(stamp=stamp, frame_id=p.frame_id, angle_min=-math.pi, angle_increment=inc,
                    scan_time=scan_time, range_min=p.range_min_m, range_max=p.range_max_m,
                    ranges=ranges.astype(np.float32), intensities=intensities)
