"""A scan as one pose would have seen it: the motion during a revolution taken out.

A spinning lidar measures its beams one after the other over a revolution (0.1 s for the A2);
a robot driving at 0.8 m/s and turning at 1.5 rad/s meanwhile moves 8 cm and turns 8.6°, so a
wall 3 m away, placed with one pose, is bent by up to 0.45 m, differently every revolution: a
tracker sees it move. Each beam's return is placed in odom with the pose at its own time (the
odometry interpolated, dompi.pose_history), then expressed from the pose at the scan's stamp and
binned again (dompi.scan_bins). Laser-geometry's high-fidelity projection in ROS does the same
with tf.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .msgs import Scan
from .pose_history import PoseHistory
from .scan_bins import bin_returns


def beam_times(scan: Scan) -> np.ndarray:
    """When each beam was measured (s, the stamp's clock)."""
    n = len(scan.ranges)
    step = abs(scan.time_increment)
    if step == 0.0 or n == 0:
        return np.full(n, scan.stamp)
    direction = 1 if scan.time_increment > 0 else -1
    order = ((np.arange(n) - scan.first_beam) * direction) % n    # 0 = measured first
    return scan.stamp - (n - 1 - order) * step


def deskewed_beam_times(scan: Scan, n: int) -> np.ndarray | None:
    """When the returns of :func:`deskew`'s copy of ``scan`` (``n`` beams over the circle from
    -π) were measured: the time of ``scan``'s beam nearest each bearing. None for a scan taken
    at one instant. A person in a revolution is where they were when the head passed them, up
    to a revolution before the stamp; the tracker folds each one in at that time. The bearing
    is the lidar's at the stamp; the beam's own was off by the robot's turn since (0.1 s of
    turning at most: under 2 ms of time at 1 rad/s)."""
    m = len(scan.ranges)
    if scan.time_increment == 0.0 or scan.angle_increment == 0.0 or m == 0 or n == 0:
        return None          # at one instant, or no bearings to tell its beams apart by
    bearing = -np.pi + 2 * np.pi / n * np.arange(n)
    nearest = np.rint((bearing - scan.angle_min) / scan.angle_increment).astype(np.int64) % m
    return beam_times(scan)[nearest]


def deskew(scan: Scan, history: PoseHistory) -> tuple[Scan, np.ndarray | None]:
    """The scan re-expressed from the pose at its stamp, and that pose (None without odometry).

    A scan taken at one instant (``time_increment`` 0, as the lockstep bench's) comes back as it
    is. Beams with no return stay +inf; a return lands in the beam nearest its new bearing.
    """
    pose = history.at(scan.stamp)
    if pose is None or scan.time_increment == 0.0 or len(scan.ranges) == 0:
        return scan, pose
    n = len(scan.ranges)
    r = scan.ranges.astype(np.float64)
    hit = np.isfinite(r)
    poses = history.at_many(beam_times(scan)[hit])
    bearing = scan.angle_min + scan.angle_increment * np.flatnonzero(hit)
    heading = poses[:, 2] + bearing
    wx = poses[:, 0] + r[hit] * np.cos(heading) - pose[0]
    wy = poses[:, 1] + r[hit] * np.sin(heading) - pose[1]
    c, s = np.cos(pose[2]), np.sin(pose[2])
    x, y = c * wx + s * wy, -s * wx + c * wy
    quality = scan.intensities[hit] if len(scan.intensities) else None
    ranges, intensities = bin_returns(np.hypot(x, y), np.arctan2(y, x), n, quality)
    # the new beams follow Scan's layout of n beams over the circle from -π
    out = dataclasses.replace(scan, ranges=ranges.astype(np.float32), time_increment=0.0, first_beam=0,
                              angle_min=-np.pi, angle_increment=2 * np.pi / n,
                              intensities=intensities if quality is not None else scan.intensities[:0])
    return out, pose
