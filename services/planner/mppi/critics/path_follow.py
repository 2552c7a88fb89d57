"""PathFollow (weight 5.0): pull the trajectory's end to the path point a little beyond the
furthest one the batch reaches, weight × ‖p_T − path[furthest + offset]‖ (Nav2)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit, prange

from dompi.config import param

from .base import PathCritic


@dataclass(frozen=True)
class PathFollowParams:
    enabled: bool = param(True)
    weight: float = param(5.0, ge=0.0)
    offset_from_furthest: int = param(6, ge=0)         # Nav2


@njit(parallel=True, cache=True)
def _score(traj, px, py, weight, costs):
    T = traj.shape[1]
    for k in prange(traj.shape[0]):
        costs[k] += weight * math.hypot(traj[k, T - 1, 0] - px, traj[k, T - 1, 1] - py)


class PathFollowCritic(PathCritic):
    name = "path_follow"
    Params = PathFollowParams

    def score(self, data) -> None:
        if not self.active(data):
            return
        i = self.target_index(data)
        _score(data.trajectories, data.path[i, 0], data.path[i, 1], self.p.weight, data.costs)
