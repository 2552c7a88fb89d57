"""Goal (active within 1.0 m, the paper, or once the path ahead has run out):
weight × mean_t ‖p_t − goal‖ (Nav2 GoalCritic)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit, prange

from dompi.config import param

from .base import Critic


@dataclass(frozen=True)
class GoalParams:
    enabled: bool = param(True)
    weight: float = param(5.0, ge=0.0)                 # Nav2
    threshold_to_consider_m: float = param(1.0, gt=0.0)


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
    Params = GoalParams

    def score(self, data) -> None:
        # past the end of the path, nothing else pulls towards the goal: consider it at any range
        if data.goal_distance > self.p.threshold_to_consider_m and len(data.path) >= 2:
            return
        _score(data.trajectories, data.goal[0], data.goal[1], self.p.weight, data.costs)
