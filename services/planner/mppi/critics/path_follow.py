"""PathFollow (weight 5.0): pull the trajectory's end to the path point a little beyond the
furthest one the batch reaches, weight × ‖p_T − path[furthest + offset]‖ (Nav2)."""

from __future__ import annotations

import math

from numba import njit, prange

from .base import Critic


@njit(parallel=True, cache=True)
def _score(traj, px, py, weight, costs):
    T = traj.shape[1]
    for k in prange(traj.shape[0]):
        costs[k] += weight * math.hypot(traj[k, T - 1, 0] - px, traj[k, T - 1, 1] - py)


class PathFollowCritic(Critic):
    name = "path_follow"

    def __init__(self, params, goal_threshold_m: float):
        super().__init__(params)
        self.goal_threshold_m = goal_threshold_m

    def score(self, data) -> None:
        if len(data.path) < 2 or data.goal_distance <= self.goal_threshold_m:
            return
        i = min(data.furthest_reached + self.p.offset_from_furthest, len(data.path) - 1)
        _score(data.trajectories, data.path[i, 0], data.path[i, 1], self.p.weight, data.costs)
