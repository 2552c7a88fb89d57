"""A circle from a segment's arc: algebraic least squares, clamped, centre behind the surface.

The lidar sees the near side of a person, so the centre must lie farther from the sensor than the
arc. The Kasa fit (linear least squares on x² + y² + D·x + E·y + F = 0) is tried first; when its
radius is out of bounds, its centre is on the sensor's side, or the arc is too short to fit, the
prior radius is used with the centre placed that far behind the points. Behind means along the
normal of the line the points lie on, away from the sensor, when they lie close to one: that is
where a circle's centre is (on the perpendicular bisector of any chord), for a person seen whole or
half hidden, and it keeps a piece of wall seen at a grazing angle a circle inside the wall, not one
standing out into the corridor. Points too scattered to give a line (a few noisy returns far away)
put it behind the nearest one, along the line of sight. The fit's RMS residual becomes part of the
measurement noise.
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


@njit(cache=True)
def _prior_centre(points, sx, sy, r, max_ratio):
    """The prior circle's centre: r behind the points' front along their line's normal, away from
    the sensor, when their spread across the line is at most ``max_ratio`` × their spread along
    it; else r behind the nearest point along its ray."""
    n = points.shape[0]
    mx, my = points[:, 0].sum() / n, points[:, 1].sum() / n
    sxx = syy = sxy = 0.0
    for i in range(n):
        u, w = points[i, 0] - mx, points[i, 1] - my
        sxx += u * u
        syy += w * w
        sxy += u * w
    half = math.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy)
    major, minor = 0.5 * (sxx + syy) + half, max(0.5 * (sxx + syy) - half, 0.0)
    if major > 0.0 and math.sqrt(minor) <= max_ratio * math.sqrt(major):
        th = 0.5 * math.atan2(2.0 * sxy, sxx - syy)       # the principal axis
        nx, ny = -math.sin(th), math.cos(th)
        if nx * (mx - sx) + ny * (my - sy) < 0.0:
            nx, ny = -nx, -ny
        front = 0.0                 # the point nearest the sensor's side of the line: the surface
        for i in range(n):
            front = min(front, (points[i, 0] - mx) * nx + (points[i, 1] - my) * ny)
        return mx + (r + front) * nx, my + (r + front) * ny
    k, best = 0, math.inf
    for i in range(n):
        d = math.hypot(points[i, 0] - sx, points[i, 1] - sy)
        if d < best:
            k, best = i, d
    px, py = points[k, 0], points[k, 1]
    if best > 0.0:
        return px + r * (px - sx) / best, py + r * (py - sy) / best
    return px + r, py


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
    cx, cy = _prior_centre(points, sx, sy, r, p.prior_line_max_ratio)
    return Circle(float(cx), float(cy), r, _rms_residual(points, cx, cy, r), False)
