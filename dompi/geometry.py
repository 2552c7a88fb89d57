"""Exact 2-D geometry shared by the simulator and the planners: oriented rectangles and circles.

The robot body is an oriented rectangle (centre, yaw, half-length along x, half-width along y);
people are circles; static obstacles are oriented boxes (walls are thin boxes) and circles.
Distances are signed: negative means inside.
"""

from __future__ import annotations

import numpy as np
from numba import njit


def to_body_frame(px, py, cx, cy, yaw):
    """Points (px, py) in the frame of a body at (cx, cy, yaw)."""
    dx, dy = np.asarray(px) - cx, np.asarray(py) - cy
    c, s = np.cos(yaw), np.sin(yaw)
    return c * dx + s * dy, -s * dx + c * dy


def rect_point_signed_distance(px, py, cx, cy, yaw, half_length, half_width):
    """Signed distance from points to the edge of an oriented rectangle (< 0 inside).

    In the rectangle's frame the distance is the box SDF: outside, the Euclidean distance to the
    nearest boundary point; inside, minus the distance to the nearest side.
    """
    lx, ly = to_body_frame(px, py, cx, cy, yaw)
    qx = np.abs(lx) - half_length
    qy = np.abs(ly) - half_width
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    inside = np.minimum(np.maximum(qx, qy), 0.0)
    return outside + inside


def rect_circle_distance(cx, cy, yaw, half_length, half_width, ox, oy, radius):
    """Signed gap between an oriented rectangle and circles (< 0 when they overlap)."""
    return rect_point_signed_distance(ox, oy, cx, cy, yaw, half_length, half_width) - radius


def rect_corners(cx, cy, yaw, half_length, half_width) -> np.ndarray:
    """The 4×2 corners of an oriented rectangle, counter-clockwise."""
    c, s = np.cos(yaw), np.sin(yaw)
    local = np.array([[half_length, half_width], [-half_length, half_width],
                      [-half_length, -half_width], [half_length, -half_width]])
    rot = np.array([[c, -s], [s, c]])
    return local @ rot.T + np.array([cx, cy])


@njit(cache=True)
def _corners_into(cx, cy, yaw, hl, hw, out):
    c, s = np.cos(yaw), np.sin(yaw)
    sx = (1.0, -1.0, -1.0, 1.0)
    sy = (1.0, 1.0, -1.0, -1.0)
    for k in range(4):
        lx, ly = sx[k] * hl, sy[k] * hw
        out[k, 0] = cx + c * lx - s * ly
        out[k, 1] = cy + s * lx + c * ly


@njit(cache=True)
def _point_segment(px, py, ax, ay, bx, by):
    ex, ey = bx - ax, by - ay
    denom = ex * ex + ey * ey
    t = 0.0
    if denom > 0.0:
        t = min(max(((px - ax) * ex + (py - ay) * ey) / denom, 0.0), 1.0)
    dx, dy = px - (ax + t * ex), py - (ay + t * ey)
    return np.sqrt(dx * dx + dy * dy)


@njit(cache=True)
def _separated(pa, pb):
    for poly in (pa, pb):
        for k in range(2):
            nx = -(poly[k + 1, 1] - poly[k, 1])
            ny = poly[k + 1, 0] - poly[k, 0]
            amin, amax, bmin, bmax = np.inf, -np.inf, np.inf, -np.inf
            for m in range(4):
                a = pa[m, 0] * nx + pa[m, 1] * ny
                b = pb[m, 0] * nx + pb[m, 1] * ny
                amin, amax = min(amin, a), max(amax, a)
                bmin, bmax = min(bmin, b), max(bmax, b)
            if amax < bmin or bmax < amin:
                return True
    return False


@njit(cache=True)
def rect_rects_distance(rect, others):
    """Distance from one rectangle [cx, cy, yaw, hl, hw] to each row of ``others`` (N×5); 0 where
    they touch or overlap. Exact: apart convex polygons have their nearest pair at a vertex of
    one and an edge of the other; overlap is the separating-axis test."""
    pa = np.empty((4, 2))
    pb = np.empty((4, 2))
    _corners_into(rect[0], rect[1], rect[2], rect[3], rect[4], pa)
    out = np.empty(others.shape[0])
    for i in range(others.shape[0]):
        o = others[i]
        _corners_into(o[0], o[1], o[2], o[3], o[4], pb)
        if not _separated(pa, pb):
            out[i] = 0.0
            continue
        best = np.inf
        for m in range(4):
            for k in range(4):
                n = (k + 1) % 4
                best = min(best, _point_segment(pa[m, 0], pa[m, 1], pb[k, 0], pb[k, 1], pb[n, 0], pb[n, 1]))
                best = min(best, _point_segment(pb[m, 0], pb[m, 1], pa[k, 0], pa[k, 1], pa[n, 0], pa[n, 1]))
        out[i] = best
    return out
