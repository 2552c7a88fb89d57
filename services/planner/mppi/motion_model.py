"""Differential-drive rollout of the sampled control sequences (compiled, parallel over samples).

Controls are the nominal sequence plus noise, clipped to the velocity limits and to what the
acceleration limits allow from the previous step, as in Nav2. The pose integrates as Nav2 does:
x += v·cos(θ)·Δt, y += v·sin(θ)·Δt with the heading before the step, then θ += ω·Δt. The heading's
cosine and sine are carried by rotation (a 5th-order series for the small angle ω·Δt, error
below 1e-9) instead of calling cos and sin at every step, and kept for the critics.
"""

from __future__ import annotations

import math

from numba import njit, prange


@njit(cache=True, inline="always")
def _small_rotation(a):
    a2 = a * a
    return 1.0 - a2 * (0.5 - a2 / 24.0), a * (1.0 - a2 * (1.0 / 6.0 - a2 / 120.0))


@njit(cache=True, inline="always")
def _rollout_one(k, state, v0, w0, nominal, noise, dt, v_min, v_max, w_max, dv_max, dw_max,
                 controls, trajectories, headings):
    x, y, th = state[0], state[1], state[2]
    c, s = math.cos(th), math.sin(th)
    v_prev, w_prev = v0, w0
    for t in range(noise.shape[1]):
        v = nominal[t, 0] + noise[k, t, 0]
        w = nominal[t, 1] + noise[k, t, 1]
        v = min(max(v, v_min), v_max)
        w = min(max(w, -w_max), w_max)
        v = min(max(v, v_prev - dv_max), v_prev + dv_max)
        w = min(max(w, w_prev - dw_max), w_prev + dw_max)
        x += v * c * dt
        y += v * s * dt
        th += w * dt
        rc, rs = _small_rotation(w * dt)
        c, s = c * rc - s * rs, s * rc + c * rs
        controls[k, t, 0] = v
        controls[k, t, 1] = w
        trajectories[k, t, 0] = x
        trajectories[k, t, 1] = y
        trajectories[k, t, 2] = th
        headings[k, t, 0] = c
        headings[k, t, 1] = s
        v_prev, w_prev = v, w


@njit(parallel=True, cache=True)
def rollout(state, v0, w0, nominal, noise, dt, v_min, v_max, w_max, a_max, alpha_max,
            controls, trajectories, headings):
    """Fill ``controls`` (K×T×2, the applied v, ω), ``trajectories`` (K×T×3, the pose after each
    step) and ``headings`` (K×T×2, cos θ and sin θ of those poses) from ``state`` (x, y, θ) and
    the measured velocity (v0, w0)."""
    for k in prange(noise.shape[0]):
        _rollout_one(k, state, v0, w0, nominal, noise, dt, v_min, v_max, w_max, a_max * dt,
                     alpha_max * dt, controls, trajectories, headings)


@njit(cache=True)
def rollout_serial(state, v0, w0, nominal, noise, dt, v_min, v_max, w_max, a_max, alpha_max,
                   controls, trajectories, headings):
    """The same for a handful of sequences (the chosen one), without a parallel launch."""
    for k in range(noise.shape[0]):
        _rollout_one(k, state, v0, w0, nominal, noise, dt, v_min, v_max, w_max, a_max * dt,
                     alpha_max * dt, controls, trajectories, headings)
