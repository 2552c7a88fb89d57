"""The MPPI update in one compiled pass: control cost, weights, weighted average of the controls.

S_k += γ · Σ_t Σ_j u_tj · δu_ktj / σ_j²  (Nav2's control cost),
w_k = exp(−(S_k − min S)/λ) / Σ exp(...),  u*_t = u_t + Σ_k w_k · δu_kt  (the paper's update).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(parallel=True, cache=True)
def control_cost(costs, nominal, noise, gamma, inv_var_v, inv_var_w):
    for k in prange(noise.shape[0]):
        s = 0.0
        for t in range(noise.shape[1]):
            s += nominal[t, 0] * noise[k, t, 0] * inv_var_v + nominal[t, 1] * noise[k, t, 1] * inv_var_w
        costs[k] += gamma * s


@njit(cache=True)
def weights(costs, temperature):
    m = costs.min()
    w = np.exp(-(costs - m) / temperature)
    return w / w.sum()


@njit(parallel=True, cache=True)
def weighted_noise(w, noise):
    """Σ_k w_k · δu_k, T×2."""
    K, T = noise.shape[0], noise.shape[1]
    out = np.zeros((T, 2), dtype=np.float64)
    for j in prange(T * 2):
        t, a = j // 2, j % 2
        s = 0.0
        for k in range(K):
            s += w[k] * noise[k, t, a]
        out[t, a] = s
    return out
