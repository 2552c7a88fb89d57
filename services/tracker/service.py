"""``python -m services.tracker``: scans in, tracks out, one Tracks message per scan.

The scan is de-skewed with the odometry (each beam placed with the pose at its own time, then
seen from the pose at the scan's stamp: dompi.deskew) and placed in the odom frame with that pose;
each person is folded in at the time the head passed them, and the published Tracks carries the
scan's stamp (every track predicted to it), so downstream latency is measurable.
A scan is placed only once the odometry has reached its stamp (odometry_gate.py).
"""

from __future__ import annotations

import sys

from dompi.msgs import Odometry, Scan, Tracks
from dompi.node import Node, run_service, service_parser
from dompi.deskew import deskew, deskewed_beam_times
from dompi.logs import DeviceWait, Throttle
from dompi.pose_history import PoseHistory

from .odometry_gate import OdometryGate
from .params import TrackerParams
from .tracker import Tracker


class TrackerService:
    def __init__(self, node: Node, params: TrackerParams):
        self.node = node
        self.tracker = Tracker(params)
        self.history = PoseHistory()
        self._last_stamp = -float("inf")
        self.old_scans = 0        # out of order or repeated stamps: dropped, never tracked backwards
        self.unplaced_scans = 0   # before any odometry: nowhere to put them, dropped
        self.gate = OdometryGate(self.history, params.service.max_extrapolation_s)
        # the lidar may start before the base: scans before the first odometry are expected then
        self._odom_wait = DeviceWait(node.log, Throttle(node.log, node.config.node.log_throttle_s),
                                     "no-odom")
        self._warm_up(params)
        node.subscribe("odom", Odometry, self.on_odom, depth=64)
        node.subscribe("scan", Scan, self.on_scan, depth=2)
        node.add_counters("tracker", lambda: {"old_scans": self.old_scans,
                                              "unplaced_scans": self.unplaced_scans,
                                              "waited_scans": self.gate.waited,
                                              "scans_without_odometry": self.gate.dropped})

    def _warm_up(self, params: TrackerParams) -> None:
        """Track a made-up walker for a few scans so the compiled kernels are ready before the
        first real person appears, then start clean."""
        import math
        import time

        import numpy as np

        from .circle_fit import fit_circle

        t0 = time.perf_counter()
        angles = -math.pi + 2 * math.pi / 800 * np.arange(800)
        for k in range(6):
            cx, cy, r = 3.0, -1.0 + 0.1 * k, 0.25
            b = np.cos(angles) * cx + np.sin(angles) * cy
            disc = b * b - (cx * cx + cy * cy - r * r)
            ranges = np.where(disc >= 0, b - np.sqrt(np.maximum(disc, 0.0)), np.inf).astype(np.float32)
            self.tracker.update(Scan(stamp=1.0 + 0.1 * k, ranges=ranges), (0.0, 0.0, 0.0))
        # a piece too short to fit (a wall seen edge-on) takes the prior circle's own kernel
        fit_circle(np.array([[4.0, 1.15], [4.1, 1.15], [4.2, 1.15]]), (0.0, 0.0), params.circle)
        if self.tracker.memory is not None:   # judged only once 1.2 s are remembered: compile now
            self.tracker.memory.evidence(np.zeros((1, 2)))
        self.tracker = Tracker(params)
        self.node.log.info("warmed up in %.2f s", time.perf_counter() - t0)

    def on_odom(self, msg: Odometry) -> None:
        ready = self.gate.on_odom(msg.stamp, (msg.x, msg.y, msg.theta))
        self._odom_wait.opened()
        for scan in ready:
            self._track(scan)

    def on_scan(self, scan: Scan) -> None:
        last = max(self._last_stamp, self.gate.pending.stamp if self.gate.pending else -float("inf"))
        if scan.stamp <= last:
            self.old_scans += 1
            self.node.warn_throttled("old-scan", f"scan dropped: stamp {scan.stamp:.3f} is not after "
                                     f"the last one's {last:.3f} ({self.old_scans} so far)")
            return
        dropped = self.gate.dropped
        ready = self.gate.on_scan(scan)
        if self.gate.dropped > dropped:
            self.node.warn_throttled("no-odom-at-scan", "scan dropped: the odometry did not reach its "
                                     f"stamp before the next scan ({self.gate.dropped} so far)")
        for s in ready:
            self._track(s)

    def _track(self, raw: Scan) -> None:
        scan, pose = deskew(raw, self.history)
        if pose is None:
            self.unplaced_scans += 1
            self._odom_wait.failed("waiting for odometry: scans are dropped until it comes",
                                   f"scan dropped: no odometry yet to place it "
                                   f"({self.unplaced_scans} so far)")
            return
        self._last_stamp = scan.stamp
        tracks = self.tracker.update(scan, pose, scan.stamp,
                                     beam_times=deskewed_beam_times(raw, len(scan.ranges)))
        self.node.publish("tracks", Tracks(stamp=scan.stamp, tracks=tracks))


def main(argv: list[str] | None = None) -> int:
    args = service_parser("python -m services.tracker", "People tracker on the dompi bus.").parse_args(argv)
    return run_service("tracker", "tracker", TrackerParams, TrackerService, check_only=args.check_config)


if __name__ == "__main__":
    sys.exit(main())
