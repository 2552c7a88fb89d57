"""``python -m services.lidar``: the RPLIDAR A2 on ``lidar.port`` (or ``LIDAR_PORT``), one Scan
per revolution in the robot frame. The device thread hands each revolution to the node's
dispatch thread; counters (damaged revolutions, resynced bytes, reconnects) are in
``dompi stats lidar`` and summarised by ``dompi hz scan``."""

from __future__ import annotations

import os
import sys

from dompi.node import Node, run_service

from .params import LidarParams
from .runner import LidarRunner
from .scan_builder import ScanBuilder
from .stream import Revolution


class LidarService:
    def __init__(self, node: Node, params: LidarParams):
        self.node = node
        self.builder = ScanBuilder(params)
        port = os.environ.get("LIDAR_PORT") or params.port
        self.runner = LidarRunner(params, port, self.on_revolution, node.log, node.config.node.log_throttle_s)
        node.add_counters("lidar", self.runner.counters)
        node.on_close(self.runner.stop)
        self.runner.start()

    def on_revolution(self, rev: Revolution, stamp: float, scan_time: float) -> None:
        """Device thread: build the Scan there, publish it on the dispatch thread."""
        scan = self.builder.build(rev, stamp, scan_time)
        self.node.call_soon(lambda: self.node.publish("scan", scan) if self.node.connected else None)


def main() -> int:
    return run_service("lidar", "lidar", LidarParams, LidarService)


if __name__ == "__main__":
    sys.exit(main())
