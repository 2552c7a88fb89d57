"""A circle from a segment's arc: algebraic least squares, clamped, centre behind the surface.

The lidar sees the near side of a person, so the centre must lie farther from the sensor than the
arc. The Kasa fit (linear least squares on x² + y² + D·x + E·y + F = 0) is tried first; when its
radius is out of bounds, its centre is on the sensor's side, or the arc is too short to fit, the
prior radius is used with the centre placed that far behind the arc's middle, along the line of
sight. The fit's RMS residual becomes part of the measurement noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import math

import numpy as np
from numba import njit

from .params import CircleParams


@dataclass
class Circle:
    x: float
    y: float
    radius: float
    residual_m: float   # RMS distance of the points to the circle
    fitted: bool        # False: the prior radius was used
    occluded: bool = False  # part of the body hidden behind something nearer
    static: bool = False    # where it stands was never seen free lately (free_space.py)
    evidence: tuple = (0, 0)  # (hits, frees) behind that judgement
    time: float | None = None  # when its returns were measured (None: at the scan's stamp)


@njit(cache=True)
def _kasa(points):
    """Centre and squared radius of the algebraic least-squares circle (Kasa), solved as 3×3
    normal equations about the points' mean; ok False when degenerate."""
    n = points.shape[0]
    mx, my = points[:, 0].mean(), points[:, 1].mean()
    suu = suw = sww = su = sw = suq = swq = sq = 0.0
    for i in range(n):
        u, w = points[i, 0] - mx, points[i, 1] - my
        q = -(u * u + w * w)
        suu += u * u
        suw += u * w
        sww += w * w
        su += u
        sw += w
        suq += u * q
        swq += w * q
        sq += q
    A = np.array([[suu, suw, su], [suw, sww, sw], [su, sw, float(n)]])
    if abs(np.linalg.det(A)) < 1e-18:
        return mx, my, -1.0, False
    D, E, F = np.linalg.solve(A, np.array([suq, swq, sq]))
    return mx - D / 2, my - E / 2, (D * D + E * E) / 4 - F, True


@njit(cache=True)
def _rms_residual(points, cx, cy, r):
    s = 0.0
    for i in range(points.shape[0]):
        d = math.hypot(points[i, 0] - cx, points[i, 1] - cy) - r
        s += d * d
    return math.sqrt(s / points.shape[0])


def fit_circle(points: np.ndarray, sensor_xy, p: CircleParams) -> Circle:
    sx, sy = float(sensor_xy[0]), float(sensor_xy[1])
    points = np.ascontiguousarray(points, dtype=np.float64)
    if len(points) >= p.min_arc_points:
        cx, cy, r2, ok = _kasa(points)
        if ok and r2 > 0:
            r = math.sqrt(r2)
            n = len(points)             # sum / n: mean's arithmetic, without its overhead
            mx, my = points[:, 0].sum() / n, points[:, 1].sum() / n
            behind = math.hypot(cx - sx, cy - sy) > math.hypot(mx - sx, my - sy)
            if p.min_radius_m <= r <= p.max_radius_m and behind:
                return Circle(float(cx), float(cy), r, _rms_residual(points, cx, cy, r), True)
    r = p.prior_radius_m
    # the nearest point of the arc is on the surface; the centre lies r behind it along the ray
    d = np.hypot(points[:, 0] - sx, points[:, 1] - sy)
    k = int(np.argmin(d))
    nx, ny = points[k]
    norm = d[k]
    ux, uy = ((nx - sx) / norm, (ny - sy) / norm) if norm > 0 else (1.0, 0.0)
    cx, cy = nx + r * ux, ny + r * uy
    return Circle(float(cx), float(cy), r, _rms_residual(points, cx, cy, r), False)
