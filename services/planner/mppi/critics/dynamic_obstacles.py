"""DynamicObstacles (the paper's DynamicObstaclesCritic, Eq. 8).

Each tracked obstacle i is predicted with constant velocity, p̂ᵢ(t) = pᵢ + vᵢ·t·Δt, and becomes a
circular forbidden zone of radius R = rᵢ + δ_padding. The robot at step t is its oriented
rectangle; the signed distance from the obstacle's centre to the rectangle's edge, minus R, below
zero is a spatio-temporal collision: J_dynamic = w_dyn · C_collision for that step.

The predictions (``data.obstacles``, M×T×2) and radii (``data.obstacle_radii``, M×T) are built by
:func:`predict`, where the two extensions live: the radius grown with the track's covariance over
the prediction time, and (here) a soft cost inside a safety band beyond R.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from dompi.msgs import Track

from .base import Critic


def predict(tracks: list[Track], robot_xy, lead_s: float, steps: int, dt: float, params) -> tuple:
    """Predicted centres (M×T×2) and forbidden radii (M×T) of the tracks that matter.

    ``lead_s`` is how old the tracks are now (their stamp to this cycle), so the prediction of
    step t is for lead_s + (t + 1)·Δt after the track was measured.
    """
    chosen = [t for t in tracks if (t.confirmed or not params.confirmed_only)
              and math.hypot(t.x - robot_xy[0], t.y - robot_xy[1]) <= params.max_range_m]
    chosen.sort(key=lambda t: math.hypot(t.x - robot_xy[0], t.y - robot_xy[1]))
    chosen = chosen[:params.max_obstacles]
    M = len(chosen)
    centres = np.zeros((M, steps, 2), dtype=np.float32)
    radii = np.zeros((M, steps), dtype=np.float32)
    tau = lead_s + dt * np.arange(1, steps + 1)
    for i, tr in enumerate(chosen):
        centres[i, :, 0] = tr.x + tr.vx * tau
        centres[i, :, 1] = tr.y + tr.vy * tau
        r = tr.radius + params.padding_m
        if params.covariance_growth:
            cov = np.asarray(tr.covariance)
            pos_var = 0.5 * (cov[0, 0] + cov[1, 1])
            vel_var = 0.5 * (cov[2, 2] + cov[3, 3])
            sigma = np.sqrt(np.maximum(pos_var + vel_var * tau**2, 0.0))
            radii[i] = r + np.minimum(params.covariance_sigmas * sigma, params.max_growth_m)
        else:
            radii[i] = r
    return centres, radii


@njit(parallel=True, cache=True)
def _score(traj, headings, centres, radii, hl, hw, step_cost, band, soft_weight, costs):
    K, T = traj.shape[0], traj.shape[1]
    M = centres.shape[0]
    circ = math.hypot(hl, hw)
    for k in prange(K):
        s = 0.0
        for t in range(T):
            x, y = traj[k, t, 0], traj[k, t, 1]
            c, sn = headings[k, t, 0], headings[k, t, 1]
            hit = False
            soft = 0.0
            for m in range(M):
                ox, oy, R = centres[m, t, 0], centres[m, t, 1], radii[m, t]
                dx, dy = ox - x, oy - y
                reach = R + circ + band
                if abs(dx) > reach or abs(dy) > reach:
                    continue
                # signed distance from the obstacle centre to the rectangle's edge
                lx, ly = c * dx + sn * dy, -sn * dx + c * dy
                qx, qy = abs(lx) - hl, abs(ly) - hw
                outside = math.hypot(max(qx, 0.0), max(qy, 0.0))
                inside = min(max(qx, qy), 0.0)
                gap = outside + inside - R
                if gap < 0.0:
                    hit = True
                    break
                if gap < band:
                    soft = max(soft, (band - gap) / band)
            if hit:
                s += step_cost
            else:
                s += soft_weight * soft / T
        costs[k] += s


class DynamicObstaclesCritic(Critic):
    name = "dynamic_obstacles"

    def __init__(self, params, collision_cost: float):
        super().__init__(params)
        self.collision_cost = collision_cost

    def score(self, data) -> None:
        if data.obstacles.shape[0] == 0:
            return
        _score(data.trajectories, data.headings, data.obstacles, data.obstacle_radii, data.half_length,
               data.half_width, self.p.weight * self.collision_cost, self.p.safety_band_m,
               self.p.soft_weight, data.costs)
