"""PathAlign (weight 3.0): keep the whole trajectory on the path, weight × the mean distance of
every n-th trajectory point to the path (Nav2). Silent until the batch reaches
``offset_from_furthest`` points along the path, and near the goal.

The nearest path point is found by walking along the path from the previous point's match (a
point moves at most v_max·Δt·n between scored points), not by scanning the whole path: the
search is windowed as in Nav2, which keeps this critic linear in K·T.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit, prange

from dompi.config import param

from ..critic_data import nearest_index
from .base import PathCritic


@dataclass(frozen=True)
class PathAlignParams:
    enabled: bool = param(True)
    weight: float = param(3.0, ge=0.0)
    offset_from_furthest: int = param(20, ge=0)        # path points reached before it acts (Nav2)
    trajectory_point_step: int = param(4, ge=1)        # score every n-th point (Nav2)


@njit(cache=True, inline="always")
def _d2(path, i, x, y):
    dx, dy = path[i, 0] - x, path[i, 1] - y
    return dx * dx + dy * dy


@njit(cache=True, inline="always")
def _descend(path, x, y, idx):
    """Walk along the path from idx while the points get closer to (x, y)."""
    n = path.shape[0]
    best = _d2(path, idx, x, y)
    while idx + 1 < n and _d2(path, idx + 1, x, y) < best:
        idx += 1
        best = _d2(path, idx, x, y)
    while idx > 0 and _d2(path, idx - 1, x, y) < best:
        idx -= 1
        best = _d2(path, idx, x, y)
    return idx, best


@njit(parallel=True, cache=True)
def _score(traj, path, step, weight, costs):
    K, T = traj.shape[0], traj.shape[1]
    start = nearest_index(path, traj[0, 0, 0], traj[0, 0, 1], 0, path.shape[0])
    for k in prange(K):
        idx = start
        s, count = 0.0, 0
        for t in range(step - 1, T, step):
            idx, d2 = _descend(path, traj[k, t, 0], traj[k, t, 1], idx)
            s += math.sqrt(d2)
            count += 1
        if count:
            costs[k] += weight * s / count


class PathAlignCritic(PathCritic):
    name = "path_align"
    Params = PathAlignParams

    def score(self, data) -> None:
        if not self.active(data):
            return
        if data.furthest_reached < self.p.offset_from_furthest:
            return
        _score(data.trajectories, data.path, self.p.trajectory_point_step, self.p.weight, data.costs)
