"""PreferForward (weight 7.0, the paper): penalise reversing, Σ_t max(−v_t, 0)·Δt."""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit, prange

from dompi.config import param

from .base import Critic


@dataclass(frozen=True)
class PreferForwardParams:
    enabled: bool = param(True)
    weight: float = param(7.0, ge=0.0)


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
    Params = PreferForwardParams

    def score(self, data) -> None:
        _score(data.controls, data.dt, self.p.weight, data.costs)
