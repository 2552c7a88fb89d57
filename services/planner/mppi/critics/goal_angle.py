"""GoalAngle (active within 1.0 m): weight × mean_t |θ_t − θ_goal| when the goal has a heading."""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit, prange

from dompi.config import param

from .base import Critic


@dataclass(frozen=True)
class GoalAngleParams:
    enabled: bool = param(True)
    weight: float = param(3.0, ge=0.0)                 # Nav2
    threshold_to_consider_m: float = param(1.0, gt=0.0)


@njit(parallel=True, cache=True)
def _score(traj, goal_yaw, weight, costs):
    K, T = traj.shape[0], traj.shape[1]
    for k in prange(K):
        s = 0.0
        for t in range(T):
            d = traj[k, t, 2] - goal_yaw
            s += abs(math.atan2(math.sin(d), math.cos(d)))
        costs[k] += weight * s / T


class GoalAngleCritic(Critic):
    name = "goal_angle"
    Params = GoalAngleParams

    def score(self, data) -> None:
        if data.goal_distance > self.p.threshold_to_consider_m or math.isnan(data.goal[2]):
            return
        _score(data.trajectories, data.goal[2], self.p.weight, data.costs)
