"""A device revolution to a Scan in the robot frame.

The RPLIDAR measures clockwise from its own 0°; the robot frame is counter-clockwise. Each point
is placed with the mounting yaw and position, then binned by its robot-frame bearing into evenly
spaced beams (dompi.scan_bins: the nearest return wins a bin, a gap of the drifting sample grid
is filled from a neighbour, a real dropout is +inf). The scan is stamped when its revolution
closed (its last sample); ``time_increment`` and ``first_beam`` say when each beam was measured,
so a consumer can de-skew it with the odometry (dompi.deskew)."""

from __future__ import annotations

import math

import numpy as np

from dompi.msgs import Scan

from dompi.scan_bins import bin_returns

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
        ranges, intensities = bin_returns(rho, np.arctan2(y, x), n, rev.quality[ok])
        inc = 2.0 * math.pi / n
        # the device turns clockwise from its 0°: the first sample's beam was measured first, and
        # the beams after it in time are the ones below it (ranges run counter-clockwise)
        first = int(np.floor((p.mount_yaw_rad - math.radians(float(rev.angle_deg[0])) + math.pi) / inc
                             + 0.5)) % n if len(rev.angle_deg) else 0
        return Scan(stamp=stamp, frame_id=p.frame_id, angle_min=-math.pi, angle_increment=inc,
                    scan_time=scan_time, time_increment=-scan_time / n, first_beam=first,
                    range_min=p.range_min_m, range_max=p.range_max_m,
                    ranges=ranges.astype(np.float32), intensities=intensities)
