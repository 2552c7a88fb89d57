"""PathAngle (weight 4.0): when the robot faces too far away from the path ahead, penalise the
angle between each trajectory's final heading and the bearing from its end to that path point
(Nav2: acts only beyond max_angle_to_furthest)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit, prange

from dompi.config import param

from .base import PathCritic


@dataclass(frozen=True)
class PathAngleParams:
    enabled: bool = param(True)
    weight: float = param(4.0, ge=0.0)
    offset_from_furthest: int = param(4, ge=0)         # Nav2
    max_angle_to_furthest_rad: float = param(0.785, ge=0.0)


@njit(parallel=True, cache=True)
def _score(traj, px, py, weight, costs):
    T = traj.shape[1]
    for k in prange(traj.shape[0]):
        x, y, th = traj[k, T - 1, 0], traj[k, T - 1, 1], traj[k, T - 1, 2]
        d = math.atan2(py - y, px - x) - th
        costs[k] += weight * abs(math.atan2(math.sin(d), math.cos(d)))


class PathAngleCritic(PathCritic):
    name = "path_angle"
    Params = PathAngleParams

    def score(self, data) -> None:
        if not self.active(data):
            return
        i = self.target_index(data)
        x, y, th = data.state
        d = math.atan2(data.path[i, 1] - y, data.path[i, 0] - x) - th
        if abs(math.atan2(math.sin(d), math.cos(d))) < self.p.max_angle_to_furthest_rad:
            return
        _score(data.trajectories, data.path[i, 0], data.path[i, 1], self.p.weight, data.costs)
