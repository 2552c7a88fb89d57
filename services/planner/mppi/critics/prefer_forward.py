"""PreferForward (weight 7.0, the paper): penalise reversing, Σ_t max(−v_t, 0)·Δt."""

from __future__ import annotations

from numba import njit, prange

from .base import Critic


@njit(parallel=True, cache=True)
def _score(controls, dt, weight, costs):
    for k in prange(controls.shape[0]):
        s = 0.0
        for t in range(controls.shape[1]):
            v = controls[k, t, 0]
            if v < 0.0:
                s -= v
        costs[k] += weight * s * dt


class PreferForwardCritic(Critic):
    name = "prefer_forward"

    def score(self, data) -> None:
        _score(data.controls, data.dt, self.p.weight, data.costs)
