"""What every critic reads: the rollouts, the path, the goal, the costmap, the obstacles.

Critics only add to ``costs``; the one shared derived value, the furthest path point the batch
reaches (Nav2's ``furthest_reached_path_point``), is computed once, on first use.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .scene import Scene


@njit(cache=True)
def nearest_index(path, x, y, lo, hi):
    """Index of the path point nearest (x, y) among path[lo:hi]."""
    lo = max(lo, 0)
    hi = min(hi, path.shape[0])
    best, best_i = np.inf, lo
    for i in range(lo, hi):
        dx, dy = path[i, 0] - x, path[i, 1] - y
        d = dx * dx + dy * dy
        if d < best:
            best, best_i = d, i
    return best_i


@njit(parallel=True, cache=True)
def _furthest(trajectories, path, search):
    K, T = trajectories.shape[0], trajectories.shape[1]
    out = np.empty(K, dtype=np.int64)
    for k in prange(K):
        out[k] = nearest_index(path, trajectories[k, T - 1, 0], trajectories[k, T - 1, 1], 0, search)
    return out.max()


@dataclass(kw_only=True)
class CriticData(Scene):
    """The scene, and the cycle's rollouts and costs."""

    trajectories: np.ndarray       # K×T×3 float32, the pose after each step
    headings: np.ndarray           # K×T×2 float32, cos θ and sin θ of those poses
    controls: np.ndarray           # K×T×2 float32, the applied v, ω
    dt: float
    costs: np.ndarray              # K float64, what critics add to
    collision_cost: float
    fail_flag: bool = False
    _furthest: int | None = None

    @property
    def half_length(self) -> float:
        return self.footprint.half_length

    @property
    def half_width(self) -> float:
        return self.footprint.half_width

    @property
    def furthest_reached(self) -> int:
        """The furthest path index any trajectory's end is nearest to."""
        if self._furthest is None:
            if len(self.path) == 0:
                self._furthest = 0
            else:
                reach = float(np.abs(self.controls[..., 0]).max()) * self.dt * self.controls.shape[1]
                spacing = max(float(np.hypot(*(self.path[1, :2] - self.path[0, :2]))), 1e-3) \
                    if len(self.path) > 1 else 1.0
                search = int(reach / spacing * 1.5) + 10
                self._furthest = int(_furthest(self.trajectories, self.path, search))
        return self._furthest
