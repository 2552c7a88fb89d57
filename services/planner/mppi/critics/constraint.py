"""Kinematic constraints: v ∈ [v_min, v_max], |ω| ≤ ω_max on the applied controls.

The motion model already clips every sample to the optimizer's limits, so with equal limits this
costs nothing; it bites when the critic's limits are tighter than the model's (e.g. a speed limit
zone) and keeps the paper's term explicit: weight × Σ_t excess·Δt. Its backing limit is the
fastest any cycle allows (``LimitsParams.reverse_mps``): the model holds each cycle to its own.
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit, prange

from dompi.config import param

from .base import Critic


@dataclass(frozen=True)
class ConstraintParams:
    enabled: bool = param(True)
    weight: float = param(4.0, ge=0.0)                 # Nav2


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
    Params = ConstraintParams

    def __init__(self, params, planner=None, limits=None):
        super().__init__(params)
        lim = limits if limits is not None else planner.limits
        self.v_min, self.v_max, self.w_max = lim.reverse_mps, lim.v_max_mps, lim.w_max_rps

    def score(self, data) -> None:
        _score(data.controls, data.dt, self.v_min, self.v_max, self.w_max, self.p.weight, data.costs)
