"""How dompi draws in Rerun, shared by the live viz service and the lockstep recorder."""

from __future__ import annotations

import numpy as np


def closed(corners: np.ndarray) -> np.ndarray:
    """A polygon's corners as a closed line strip."""
    return np.vstack([corners, corners[:1]])


def cost_colors(costs) -> np.ndarray:
    """One RGB per sampled trajectory: green for the cheapest, red for the dearest (and for an
    infinite cost)."""
    c = np.asarray(costs, np.float64)
    finite = np.isfinite(c)
    lo = c[finite].min() if finite.any() else 0.0
    span = np.ptp(c[finite]) if finite.any() else 1.0
    shade = np.clip(np.where(finite, (c - lo) / (span or 1.0), 1.0), 0.0, 1.0)
    return np.column_stack([255 * shade, 255 * (1 - shade), np.full_like(shade, 60)]).astype(np.uint8)
