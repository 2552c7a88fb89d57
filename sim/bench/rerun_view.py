"""A lockstep episode written to a Rerun recording: world, scan, people, tracks, plans, scalars.

Entity layout (2-D, odom frame): ``world/static`` obstacles, ``world/robot`` footprint,
``world/people`` truth, ``scan`` hit points, ``tracks`` with velocity arrows and ids,
``plan/reference``, ``plan/chosen`` trajectory, ``plan/samples`` (a few, coloured by cost),
``plan/predictions`` (obstacle centres over the horizon); time series under ``plots/``.
"""

from __future__ import annotations

import math

import numpy as np
import rerun as rr

from dompi.geometry import rect_corners
from dompi.rerun_style import closed as _closed
from dompi.rerun_style import cost_colors


class EpisodeRecorder:
    """An ``observer`` for run_episode that logs every step to the current Rerun recording."""

    def __init__(self, episode, prefix: str = "sim"):
        self.p = prefix
        self.episode = episode
        rr.log(f"{prefix}/world/static", rr.LineStrips2D(
            [_closed(b.corners()) for b in episode.static.boxes], colors=[90, 90, 90]), static=True)
        if episode.static.circles:
            rr.log(f"{prefix}/world/pillars", rr.Points2D(
                [[c.cx, c.cy] for c in episode.static.circles],
                radii=[c.radius for c in episode.static.circles], colors=[90, 90, 90]), static=True)
        rr.log(f"{prefix}/plan/reference", rr.LineStrips2D([episode.route[:, :2]], colors=[0, 0, 0]),
               static=True)
        rr.log(f"{prefix}/world/goal", rr.Points2D([episode.goal[:2]], radii=[0.25],
                                                    colors=[255, 200, 0]), static=True)

    def __call__(self, world, scan, tracks, planner, cmd) -> None:
        p = self.p
        rr.set_time("sim", duration=world.t)
        r, fp = world.robot, world.footprint
        rr.log(f"{p}/world/robot", rr.LineStrips2D(
            [_closed(rect_corners(r.x, r.y, r.theta, fp.half_length, fp.half_width))],
            colors=[0, 120, 255]))
        if len(world.crowd):
            rr.log(f"{p}/world/people", rr.Points2D(world.crowd.pos, radii=world.crowd.radius,
                                                    colors=[220, 40, 40]))
        if scan is not None and world.t - scan.stamp < 1e-9:
            ang = scan.angle_min + scan.angle_increment * np.arange(len(scan.ranges)) + r.theta
            ok = np.isfinite(scan.ranges)
            pts = np.column_stack([r.x + scan.ranges[ok] * np.cos(ang[ok]),
                                   r.y + scan.ranges[ok] * np.sin(ang[ok])])
            rr.log(f"{p}/scan", rr.Points2D(pts, radii=0.02, colors=[0, 170, 0]))
        if tracks:
            xy = np.array([[t.x, t.y] for t in tracks])
            vel = np.array([[t.vx, t.vy] for t in tracks])
            rr.log(f"{p}/tracks", rr.Points2D(xy, radii=[t.radius for t in tracks],
                                              labels=[f"#{t.id}" for t in tracks],
                                              colors=[255, 140, 0]))
            rr.log(f"{p}/tracks/velocity", rr.Arrows2D(origins=xy, vectors=vel, colors=[255, 140, 0]))
        else:
            rr.log(f"{p}/tracks", rr.Clear(recursive=True))
        last = getattr(planner, "last", None)
        if last is not None:
            rr.log(f"{p}/plan/chosen", rr.LineStrips2D([last.optimal[:, :2]], colors=[0, 90, 255],
                                                       radii=0.02))
            if len(last.samples):
                rr.log(f"{p}/plan/samples", rr.LineStrips2D(list(last.samples[:, :, :2]),
                                                            colors=cost_colors(last.sample_costs)))
            preds = getattr(last, "predictions", None)
            if preds is not None and len(preds):
                rr.log(f"{p}/plan/predictions", rr.Points2D(preds.reshape(-1, 2), radii=0.03,
                                                            colors=[255, 140, 0, 90]))
        rr.log(f"{p}/plots/cmd_v", rr.Scalars(cmd.v))
        rr.log(f"{p}/plots/cmd_w", rr.Scalars(cmd.w))
        if world.ped_gaps.size:
            rr.log(f"{p}/plots/nearest_person_gap_m", rr.Scalars(float(world.ped_gaps.min())))
        ms = getattr(planner, "last_cycle_ms", None)
        if ms is not None and math.isfinite(ms):
            rr.log(f"{p}/plots/cycle_ms", rr.Scalars(ms))
