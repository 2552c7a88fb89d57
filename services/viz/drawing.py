"""What each message looks like in Rerun (odom frame, 2-D); no Zenoh here.

Entities: ``world/robot`` footprint, ``world/scan`` points, ``world/tracks`` (ids, radii) with
``world/tracks/velocity`` arrows, ``world/plan/predictions`` (obstacle centres over the horizon),
``world/plan/samples`` (coloured by cost: green cheap, red dear), ``world/plan/chosen``,
``world/plan/reference``, ``world/goal``, ``world/people`` (sim truth), ``world/safety/field`` (the
protective field of the request, coloured by the layer's action) with ``world/safety/triggers``
(the returns inside it); scalars under ``plots/`` (``plots/cmd_vel/v_sent``: after the layer)."""

from __future__ import annotations

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from dompi.geometry import rect_corners
from dompi.rerun_style import closed, cost_colors


def blueprint() -> rrb.Blueprint:
    return rrb.Blueprint(rrb.Horizontal(
        rrb.Spatial2DView(origin="world", name="odom"),
        rrb.Vertical(
            rrb.TimeSeriesView(origin="plots/cmd_vel", name="cmd_vel (m/s, rad/s)"),
            rrb.TimeSeriesView(origin="plots/cycle_ms", name="planner cycle (ms)"),
            rrb.TimeSeriesView(origin="plots/nearest_person_m", name="nearest person (m)"),
        ),
        column_shares=[3, 2],
    ), collapse_panels=True)


def robot(x: float, y: float, theta: float, length: float, width: float) -> None:
    rr.log("world/robot", rr.LineStrips2D([closed(rect_corners(x, y, theta, length / 2, width / 2))],
                                          colors=[0, 120, 255], radii=0.015))


def scan(msg, pose) -> None:
    x, y, th = pose
    ang = msg.angle_min + msg.angle_increment * np.arange(len(msg.ranges)) + th
    ok = np.isfinite(msg.ranges)
    r = msg.ranges[ok].astype(float)
    pts = np.column_stack([x + r * np.cos(ang[ok]), y + r * np.sin(ang[ok])])
    rr.log("world/scan", rr.Points2D(pts, radii=0.02, colors=[0, 170, 0]))


def tracks(msg) -> None:
    if not msg.tracks:
        rr.log("world/tracks", rr.Clear(recursive=True))
        return
    xy = np.array([[t.x, t.y] for t in msg.tracks])
    vel = np.array([[t.vx, t.vy] for t in msg.tracks])
    rr.log("world/tracks", rr.Points2D(xy, radii=[t.radius for t in msg.tracks],
                                       labels=[f"#{t.id}" for t in msg.tracks], colors=[255, 140, 0]))
    rr.log("world/tracks/velocity", rr.Arrows2D(origins=xy, vectors=vel, colors=[255, 140, 0]))


def local_plan(msg) -> None:
    if len(msg.trajectory):
        rr.log("world/plan/chosen", rr.LineStrips2D([msg.trajectory[:, :2]], colors=[0, 90, 255], radii=0.02))
    if len(msg.samples):
        rr.log("world/plan/samples", rr.LineStrips2D(list(msg.samples[:, :, :2]),
                                                     colors=cost_colors(msg.sample_costs), radii=0.008))
    if len(msg.predictions):
        rr.log("world/plan/predictions", rr.Points2D(msg.predictions.reshape(-1, 2), radii=0.03,
                                                     colors=[255, 140, 0, 90]))
    rr.log("plots/cycle_ms", rr.Scalars(msg.cycle_ms))


def reference(msg) -> None:
    rr.log("world/plan/reference", rr.LineStrips2D([msg.poses[:, :2]], colors=[40, 40, 40], radii=0.01))


def goal(msg) -> None:
    rr.log("world/goal", rr.Points2D([[msg.x, msg.y]], radii=[msg.tolerance], colors=[255, 200, 0]))


def cmd_vel(msg) -> None:
    rr.log("plots/cmd_vel/v", rr.Scalars(msg.v))
    rr.log("plots/cmd_vel/w", rr.Scalars(msg.w))


SAFETY_COLORS = {"clear": [0, 160, 255], "slowdown": [255, 190, 0], "approach": [255, 110, 0],
                 "stop": [230, 0, 0], "no_scan": [160, 0, 160], "off": [128, 128, 128]}


def _to_odom(points: np.ndarray, pose) -> np.ndarray:
    x, y, th = pose
    c, s = np.cos(th), np.sin(th)
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    return np.column_stack([x + c * p[:, 0] - s * p[:, 1], y + s * p[:, 0] + c * p[:, 1]])


def safety(msg, pose) -> None:
    color = SAFETY_COLORS.get(msg.action, [128, 128, 128])
    if len(msg.field):
        rr.log("world/safety/field", rr.LineStrips2D([_to_odom(msg.field, pose)], colors=[color],
                                                     radii=0.01, labels=[msg.action]))
    rr.log("world/safety/triggers", rr.Points2D(_to_odom(msg.triggers, pose), radii=0.04, colors=[color]))
    rr.log("plots/cmd_vel/v_sent", rr.Scalars(msg.v))


def truth(msg, nearest_m: float | None) -> None:
    if len(msg.pedestrians):
        p = msg.pedestrians
        rr.log("world/people", rr.Points2D(p[:, :2], radii=p[:, 4], colors=[220, 40, 40, 120],
                                           labels=[f"p{i}" for i in msg.pedestrian_ids]))
    if nearest_m is not None:
        rr.log("plots/nearest_person_m", rr.Scalars(nearest_m))
