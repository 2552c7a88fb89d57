"""``python -m services.lidar``: the RPLIDAR A2 on ``lidar.port`` (or ``LIDAR_PORT``), one Scan
per revolution in the robot frame. The device thread hands each revolution to the node's
dispatch thread; counters (damaged revolutions, resynced bytes, reconnects) are in
``dompi stats lidar`` and summarised by ``dompi hz scan``."""

from __future__ import annotations

import os
import sys

from dompi.devices import check_serial_url
from dompi.node import Node, run_service, service_parser

from .params import LidarParams
from .runner import LidarRunner
from .scan_builder import ScanBuilder
from .stream import Revolution


class LidarService:
    def __init__(self, node: Node, params: LidarParams):
        self.node = node
        self.builder = ScanBuilder(params)
        port = lidar_port(params)
        self.runner = LidarRunner(params, port, self.on_revolution, node.log, node.config.node.log_throttle_s)
        node.add_counters("lidar", self.runner.counters)
        node.on_close(self.runner.stop)
        self.runner.start()

    def on_revolution(self, rev: Revolution, stamp: float, scan_time: float) -> None:
        """Device thread: build the Scan there, publish it on the dispatch thread."""
        scan = self.builder.build(rev, stamp, scan_time)
        self.node.call_soon(lambda: self.node.publish("scan", scan) if self.node.connected else None)


def lidar_port(params: LidarParams) -> str:
    """``LIDAR_PORT`` or ``lidar.port``; a URL scheme pyserial does not know is refused."""
    port = os.environ.get("LIDAR_PORT") or params.port
    check_serial_url(port, "LIDAR_PORT" if os.environ.get("LIDAR_PORT") else "lidar.port")
    return port


def main(argv: list[str] | None = None) -> int:
    args = service_parser("python -m services.lidar", "RPLIDAR A2 driver on the dompi bus.").parse_args(argv)
    return run_service("lidar", "lidar", LidarParams, LidarService, check=lidar_port,
                       check_only=args.check_config)


if __name__ == "__main__":
    sys.exit(main())
