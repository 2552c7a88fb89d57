"""Kinematic constraints: v ∈ [v_min, v_max], |ω| ≤ ω_max on the applied controls.

The motion model already clips every sample to the optimizer's limits, so with equal limits this
costs nothing; it bites when the critic's limits are tighter than the model's (e.g. a speed limit
zone) and keeps the paper's term explicit: weight × Σ_t excess·Δt.
"""

from __future__ import annotations

from numba import njit, prange

from .base import Critic


@njit(parallel=True, cache=True)
def _score(controls, dt, v_min, v_max, w_max, weight, costs):
    for k in prange(controls.shape[0]):
        s = 0.0
        for t in range(controls.shape[1]):
            v, w = controls[k, t, 0], controls[k, t, 1]
            s += max(v - v_max, 0.0) + max(v_min - v, 0.0) + max(abs(w) - w_max, 0.0)
        costs[k] += weight * s * dt


class ConstraintCritic(Critic):
    name = "constraint"

    def __init__(self, params, v_min: float, v_max: float, w_max: float):
        super().__init__(params)
        self.v_min, self.v_max, self.w_max = v_min, v_max, w_max

    def score(self, data) -> None:
        _score(data.controls, data.dt, self.v_min, self.v_max, self.w_max, self.p.weight, data.costs)
