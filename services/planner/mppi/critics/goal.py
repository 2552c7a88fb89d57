"""Goal (active within 1.0 m, the paper): weight × mean_t ‖p_t − goal‖ (Nav2 GoalCritic)."""

from __future__ import annotations

import math

from numba import njit, prange

from .base import Critic


@njit(parallel=True, cache=True)
def _score(traj, gx, gy, weight, costs):
    K, T = traj.shape[0], traj.shape[1]
    for k in prange(K):
        s = 0.0
        for t in range(T):
            s += math.hypot(traj[k, t, 0] - gx, traj[k, t, 1] - gy)
        costs[k] += weight * s / T


class GoalCritic(Critic):
    name = "goal"

    def score(self, data) -> None:
        if data.goal_distance > self.p.threshold_to_consider_m:
            return
        _score(data.trajectories, data.goal[0], data.goal[1], self.p.weight, data.costs)
