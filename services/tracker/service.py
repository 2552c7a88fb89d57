"""``python -m services.tracker``: scans in, tracks out, one Tracks message per scan.

The scan is placed in the odom frame with the robot's pose at the scan's stamp (interpolated from
odom); the published Tracks carries the scan's stamp, so downstream latency is measurable.
"""

from __future__ import annotations

import sys

from dompi.msgs import Odometry, Scan, Tracks
from dompi.node import Node, run_service
from dompi.pose_history import PoseHistory

from .params import TrackerParams
from .tracker import Tracker


class TrackerService:
    def __init__(self, node: Node, params: TrackerParams):
        self.node = node
        self.tracker = Tracker(params)
        self.history = PoseHistory()
        node.subscribe("odom", Odometry, self.on_odom, depth=64)
        node.subscribe("scan", Scan, self.on_scan, depth=2)

    def on_odom(self, msg: Odometry) -> None:
        self.history.add(msg.stamp, (msg.x, msg.y, msg.theta))

    def on_scan(self, scan: Scan) -> None:
        pose = self.history.at(scan.stamp)
        if pose is None:
            self.node.warn_throttled("no-odom", "scan dropped: no odometry yet to place it")
            return
        tracks = self.tracker.update(scan, pose, scan.stamp)
        self.node.publish("tracks", Tracks(stamp=scan.stamp, tracks=tracks))


def main() -> int:
    return run_service("tracker", "tracker", TrackerParams, TrackerService)


if __name__ == "__main__":
    sys.exit(main())
