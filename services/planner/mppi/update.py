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


@njit(cache=True)
def weighted_noise(w, noise):
    """Σ_k w_k · δu_k, T×2, summed over k in order; sample by sample, so the noise is read in
    the order it lies (summed per step and axis, the reads went K apart: slower on one thread,
    no faster on two)."""
    K, T = noise.shape[0], noise.shape[1]
    out = np.zeros((T, 2), dtype=np.float64)
    for k in range(K):
        wk = w[k]
        for t in range(T):
            out[t, 0] += wk * noise[k, t, 0]
            out[t, 1] += wk * noise[k, t, 1]
    return out
