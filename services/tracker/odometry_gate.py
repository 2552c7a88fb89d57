"""Scans wait for the odometry to reach them before they are placed, as ROS's tf message filter
waits for a transform.

Odometry comes every 20 ms and may arrive after the scan it should place; a pose guessed ahead
of the newest odometry is wrong exactly when the robot changes its turn, and one scan placed a
few degrees off moves every wall at once: the tracker sees them all walk. So a scan beyond the
newest odometry is held until odometry at or past its stamp arrives. One still held when the
next scan comes is let through with at most ``max_extrapolation_s`` of the pose guessed ahead,
or dropped and counted.
"""

from __future__ import annotations

from dompi.msgs import Scan
from dompi.pose_history import PoseHistory


class OdometryGate:
    def __init__(self, history: PoseHistory, max_extrapolation_s: float):
        self.history = history
        self.max_extrapolation_s = max_extrapolation_s
        self.pending: Scan | None = None
        self.waited = 0            # held until the odometry reached them
        self.dropped = 0           # the odometry did not reach them before the next scan

    def on_odom(self, stamp: float, pose: tuple) -> list[Scan]:
        """Take a pose; the held scan, if the odometry has now reached it."""
        self.history.add(stamp, pose)
        if self.pending is not None and self.history.newest >= self.pending.stamp:
            ready, self.pending = self.pending, None
            return [ready]
        return []

    def on_scan(self, scan: Scan) -> list[Scan]:
        """The scans to place now, oldest first: the one held (if it may still be placed) and
        this one, unless it must wait. Before any odometry nothing is held (the caller counts
        the scans it cannot place)."""
        ready = []
        if self.pending is not None:
            held, self.pending = self.pending, None
            if held.stamp - self.history.newest <= self.max_extrapolation_s:
                ready.append(held)
            else:
                self.dropped += 1
        if self.history.stamps and self.history.newest < scan.stamp:
            self.waited += 1
            self.pending = scan
        else:
            ready.append(scan)
        return ready
