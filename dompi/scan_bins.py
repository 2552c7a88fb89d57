"""Returns (range, bearing) into a Scan's evenly spaced beams.

Beam i looks along -π + i·2π/n. Each return goes to the beam nearest its bearing (the nearest
return wins a beam). A sample grid that drifts against the beams (a lidar motor never exactly at
its rate, or a scan re-expressed from another pose) leaves a beam empty where two returns
straddle it; such a beam, alone between two beams with returns, takes the nearer return within
3/4 of a beam spacing. Two or more empty beams in a row are a real gap and stay +inf: filled from
each side, the three beams between two people abreast 8 m out lost one at each binning (the
device's, then de-skew's), and the tracker saw one wide body, a wall, for a second or two."""

from __future__ import annotations

import math

import numpy as np


def bin_returns(rho: np.ndarray, bearing: np.ndarray, n: int,
                quality: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Ranges (n, float64, +inf where empty) and the winning return's quality (n, float32)."""
    inc = 2.0 * math.pi / n
    f = (np.asarray(bearing, np.float64) + math.pi) / inc
    primary = np.floor(f + 0.5).astype(np.int64)
    idx = primary % n
    ranges = np.full(n, np.inf)
    np.minimum.at(ranges, idx, rho)
    other = np.where(f >= primary, primary + 1, primary - 1)
    near = np.abs(f - other) <= 0.75
    fill = np.full(n, np.inf)
    np.minimum.at(fill, other[near] % n, rho[near])
    got = np.isfinite(ranges)
    hole = ~got & np.roll(got, 1) & np.roll(got, -1)      # one empty beam between two returns
    ranges = np.where(hole, fill, ranges)
    intensities = np.zeros(n, np.float32)
    if quality is not None and np.isfinite(ranges).any() and len(rho):
        order = np.lexsort((rho, idx))
        first = order[np.concatenate(([True], idx[order][1:] != idx[order][:-1]))]
        intensities[idx[first]] = quality[first]
    return ranges, intensities
