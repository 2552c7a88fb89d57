"""``python -m services.viz --save FILE.rrd | --spawn``: the live stack in Rerun.

Subscribes to scan, odom, tracks, local_plan, plan, goal, cmd_vel, safety and sim/truth and draws them on
the wall-clock timeline ``wall`` with a blueprint (the odom map beside the command, cycle-time and
nearest-person plots). Headless with ``--save``; the file is complete when the service stops."""

from __future__ import annotations

import sys

import numpy as np
import rerun as rr

from dompi.geometry import rect_circle_distance
from dompi.msgs import CmdVel, Goal, LocalPlan, Odometry, Path, Safety, Scan, SimTruth, Tracks
from dompi.node import Node, run_service, service_parser
from dompi.planning import Footprint
from dompi.pose_history import PoseHistory

from . import drawing
from .params import VizParams


class VizService:
    def __init__(self, node: Node, p: VizParams):
        self.node = node
        self.p = p
        self.footprint = Footprint.of(node.config.footprint)
        self.history = PoseHistory()
        self.pose = None
        self._n_scan = self._n_plan = 0
        node.subscribe("odom", Odometry, self.on_odom, depth=64)
        node.subscribe("scan", Scan, self.on_scan, depth=4)
        node.subscribe("tracks", Tracks, self.on_tracks, depth=8)
        node.subscribe("local_plan", LocalPlan, self.on_local_plan, depth=8)
        node.subscribe("plan", Path, self.on_path, depth=4)
        node.subscribe("goal", Goal, self.on_goal, depth=4)
        node.subscribe("cmd_vel", CmdVel, self.on_cmd, depth=16)
        node.subscribe("sim/truth", SimTruth, self.on_truth, depth=16)
        node.subscribe("safety", Safety, self.on_safety, depth=16)
        node.on_close(rr.disconnect)

    @staticmethod
    def _at(stamp: float) -> None:
        rr.set_time("wall", timestamp=stamp)

    def on_odom(self, m: Odometry) -> None:
        self.history.add(m.stamp, (m.x, m.y, m.theta))
        self.pose = (m.x, m.y, m.theta)
        self._at(m.stamp)
        drawing.robot(m.x, m.y, m.theta, self.footprint.length, self.footprint.width)

    def on_scan(self, m: Scan) -> None:
        self._n_scan += 1
        pose = self.history.at(m.stamp)
        if pose is None or self._n_scan % self.p.scan_every:
            return
        self._at(m.stamp)
        drawing.scan(m, pose)

    def on_tracks(self, m: Tracks) -> None:
        self._at(m.stamp)
        drawing.tracks(m)

    def on_local_plan(self, m: LocalPlan) -> None:
        self._n_plan += 1
        if self._n_plan % self.p.plan_every:
            return
        self._at(m.stamp)
        drawing.local_plan(m)

    def on_path(self, m: Path) -> None:
        self._at(m.stamp)
        drawing.reference(m)

    def on_goal(self, m: Goal) -> None:
        self._at(m.stamp)
        drawing.goal(m)

    def on_cmd(self, m: CmdVel) -> None:
        self._at(m.stamp)
        drawing.cmd_vel(m)

    def on_safety(self, m: Safety) -> None:
        pose = self.history.at(m.stamp)
        if pose is None:
            return
        self._at(m.stamp)
        drawing.safety(m, pose)

    def on_truth(self, m: SimTruth) -> None:
        self._at(m.stamp)
        nearest = None
        if len(m.pedestrians):
            p = m.pedestrians
            gaps = rect_circle_distance(m.x, m.y, m.theta, self.footprint.half_length,
                                        self.footprint.half_width, p[:, 0], p[:, 1], p[:, 4])
            nearest = float(np.min(gaps))
        drawing.truth(m, nearest)


def main(argv: list[str] | None = None) -> int:
    ap = service_parser("python -m services.viz", __doc__.split("\n\n")[0])
    out = ap.add_mutually_exclusive_group()
    out.add_argument("--save", metavar="FILE.rrd", help="write a recording (headless)")
    out.add_argument("--spawn", action="store_true", help="open a Rerun viewer")
    args = ap.parse_args(argv)
    if args.check_config:
        return run_service("viz", "viz", VizParams, VizService, check_only=True)
    if not (args.save or args.spawn):
        ap.error("one of the arguments --save --spawn is required")
    rr.init("dompi", spawn=False)
    if args.save:
        rr.save(args.save, default_blueprint=drawing.blueprint())
    else:
        rr.spawn(default_blueprint=drawing.blueprint())
    return run_service("viz", "viz", VizParams, VizService)


if __name__ == "__main__":
    sys.exit(main())
