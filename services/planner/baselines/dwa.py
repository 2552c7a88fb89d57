"""The Dynamic Window Approach (Fox, Burgard & Thrun 1997), scored like Nav2's DWB.

Every control step: the dynamic window is the set of (v, ω) reachable within ``window_s`` under
the acceleration limits, intersected with the velocity limits; it is sampled on a grid, each pair
is simulated at constant velocity for ``sim_time_s``, and scored. Costs (DWB's critics):
- obstacle: the trajectory's footprint against the current scan's returns (as DWB's
  ObstacleFootprint on a costmap): touching them rejects the pair; otherwise 1/clearance;
- path distance: the end point's distance to the reference path (PathDist);
- goal distance: the end point's distance to the look-ahead point on the path (GoalDist);
- heading: the end heading against the bearing to that point (PathAlign-like);
- speed: a preference for going fast, (v_max − v).
People are only what the current scan shows, where they stand now: DWA predicts nothing.
"""

from __future__ import annotations

import math
import numpy as np
from numba import njit, prange

from dompi.planning import Command, Observation, Status

from ..params import DWAParams, PlannerParams, load_params


@njit(parallel=True, cache=True)
def _clearances(x0, y0, th0, vs, ws, steps, dt, pts, hl, hw):
    """Per (v, ω): the smallest footprint-to-return distance along the constant-velocity arc
    (negative when a return lies inside the footprint), and the end pose."""
    n = vs.shape[0]
    clear = np.empty(n)
    ends = np.empty((n, 3))
    for i in prange(n):
        x, y, th = x0, y0, th0
        best = 1e9
        for _ in range(steps):
            x += vs[i] * math.cos(th) * dt
            y += vs[i] * math.sin(th) * dt
            th += ws[i] * dt
            c, s = math.cos(th), math.sin(th)
            for j in range(pts.shape[0]):
                dx, dy = pts[j, 0] - x, pts[j, 1] - y
                lx, ly = c * dx + s * dy, -s * dx + c * dy
                qx, qy = abs(lx) - hl, abs(ly) - hw
                d = math.hypot(max(qx, 0.0), max(qy, 0.0)) + min(max(qx, qy), 0.0)
                if d < best:
                    best = d
        clear[i] = best
        ends[i, 0], ends[i, 1], ends[i, 2] = x, y, th
    return clear, ends


class DWA:
    name = "dwa"

    def __init__(self, params: PlannerParams | None = None):
        params = params or load_params()
        self.p: DWAParams = params.dwa
        self.lim = params.limits

    def reset(self, rng: np.random.Generator) -> None:
        self._progress = 0

    def plan(self, obs: Observation) -> Command:
        p, lim = self.p, self.lim
        x, y, th = (float(v) for v in obs.pose)
        if math.hypot(obs.goal.x - x, obs.goal.y - y) <= obs.goal.tolerance:
            return Command(0.0, 0.0, {"status": Status.GOAL_REACHED.value})
        v0, w0 = (float(v) for v in obs.velocity)
        vs = np.linspace(max(lim.v_min_mps, v0 - lim.accel_mps2 * p.window_s),
                         min(lim.v_max_mps, v0 + lim.accel_mps2 * p.window_s), p.v_samples)
        ws = np.linspace(max(-lim.w_max_rps, w0 - lim.yaw_accel_rps2 * p.window_s),
                         min(lim.w_max_rps, w0 + lim.yaw_accel_rps2 * p.window_s), p.w_samples)
        V, W = (a.ravel() for a in np.meshgrid(vs, ws))
        pts = self._returns(obs, x, y)
        steps = max(1, int(round(p.sim_time_s / p.sim_dt_s)))
        clear, ends = _clearances(x, y, th, V, W, steps, p.sim_dt_s, pts,
                                  obs.footprint.half_length, obs.footprint.half_width)
        path = obs.path[:, :2] if len(obs.path) else np.array([[obs.goal.x, obs.goal.y]])
        target = self._lookahead(path, x, y)
        d_path = np.min(np.hypot(ends[:, None, 0] - path[None, self._progress:self._progress + 200, 0],
                                 ends[:, None, 1] - path[None, self._progress:self._progress + 200, 1]),
                        axis=1)
        d_goal = np.hypot(ends[:, 0] - target[0], ends[:, 1] - target[1])
        bearing = np.arctan2(target[1] - ends[:, 1], target[0] - ends[:, 0]) - ends[:, 2]
        heading = np.abs(np.arctan2(np.sin(bearing), np.cos(bearing)))
        cost = (p.obstacle_weight / np.maximum(clear, 1e-3) + p.path_weight * d_path
                + p.goal_weight * d_goal + p.heading_weight * heading
                + p.speed_weight * (lim.v_max_mps - V))
        cost[clear <= p.safety_margin_m] = np.inf
        if not np.isfinite(cost).any():
            return Command(0.0, 0.0, {"status": "no admissible velocity"})
        best = int(np.argmin(cost))
        return Command(float(V[best]), float(W[best]), {"status": "ok"})

    def _returns(self, obs: Observation, x: float, y: float) -> np.ndarray:
        """The scan's returns in the odom frame, within obstacle_range_m of the robot."""
        if obs.scan is None:
            return np.zeros((0, 2))
        sx, sy, sth = obs.scan_pose
        r = obs.scan.ranges.astype(np.float64)
        ok = np.isfinite(r) & (r <= self.p.obstacle_range_m)
        ang = obs.scan.angle_min + obs.scan.angle_increment * np.nonzero(ok)[0] + sth
        return np.column_stack([sx + r[ok] * np.cos(ang), sy + r[ok] * np.sin(ang)])

    def _lookahead(self, path: np.ndarray, x: float, y: float) -> np.ndarray:
        seg = path[self._progress:self._progress + 400]
        self._progress += int(np.argmin(np.hypot(seg[:, 0] - x, seg[:, 1] - y)))
        ahead = np.hypot(path[self._progress:, 0] - x, path[self._progress:, 1] - y)
        beyond = np.nonzero(ahead >= self.p.lookahead_m)[0]
        return path[self._progress + beyond[0]] if len(beyond) else path[-1]
