"""Exact geometry against brute force on densely sampled boundaries."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from dompi.geometry import rect_circle_distance, rect_corners, rect_point_signed_distance, rect_rects_distance

coord = st.floats(-5, 5)
half = st.floats(0.05, 2.0)
yaw = st.floats(-np.pi, np.pi)


def boundary(cx, cy, th, hl, hw, n=4000) -> np.ndarray:
    c = rect_corners(cx, cy, th, hl, hw)
    pts = []
    for i in range(4):
        a, b = c[i], c[(i + 1) % 4]
        t = np.linspace(0, 1, n // 4, endpoint=False)[:, None]
        pts.append(a + t * (b - a))
    return np.vstack(pts)


def inside(px, py, cx, cy, th, hl, hw) -> bool:
    c, s = np.cos(th), np.sin(th)
    lx, ly = c * (px - cx) + s * (py - cy), -s * (px - cx) + c * (py - cy)
    return abs(lx) <= hl and abs(ly) <= hw


@settings(max_examples=150, deadline=None)
@given(coord, coord, yaw, half, half, coord, coord)
def test_point_distance_matches_brute_force(cx, cy, th, hl, hw, px, py):
    b = boundary(cx, cy, th, hl, hw)
    brute = np.hypot(b[:, 0] - px, b[:, 1] - py).min()
    if inside(px, py, cx, cy, th, hl, hw):
        brute = -brute
    spacing = 2 * (hl + hw) * 4 / len(b)
    got = float(rect_point_signed_distance(px, py, cx, cy, th, hl, hw))
    assert abs(got - brute) <= spacing, (got, brute)


@settings(max_examples=150, deadline=None)
@given(coord, coord, yaw, half, half, coord, coord, st.floats(0.05, 1.0))
def test_rect_circle_overlap_matches_brute_force(cx, cy, th, hl, hw, ox, oy, r):
    gap = float(rect_circle_distance(cx, cy, th, hl, hw, ox, oy, r))
    b = boundary(cx, cy, th, hl, hw)
    touches_edge = np.hypot(b[:, 0] - ox, b[:, 1] - oy).min() <= r
    center_inside = inside(ox, oy, cx, cy, th, hl, hw)
    spacing = 2 * (hl + hw) * 4 / len(b)
    if abs(gap) > spacing:  # away from the tangent case, the predicate must agree exactly
        assert (gap < 0) == (touches_edge or center_inside)


@settings(max_examples=120, deadline=None)
@given(st.tuples(coord, coord, yaw, half, half), st.tuples(coord, coord, yaw, half, half))
def test_rect_rect_distance_matches_brute_force(a, b):
    ba, bb = boundary(*a, n=800), boundary(*b, n=800)
    diff = ba[:, None, :] - bb[None, :, :]
    brute = np.hypot(diff[..., 0], diff[..., 1]).min()
    got = float(rect_rects_distance(np.array(a, float), np.array([b], float))[0])
    tol = 2 * 4 * (max(a[3], b[3]) + max(a[4], b[4])) / 800
    contained = inside(b[0], b[1], *a) or inside(a[0], a[1], *b)
    if got == 0.0:
        assert brute <= tol or contained, f"overlap reported but boundaries {brute:.4f} apart"
    else:
        assert not contained
        assert abs(got - brute) <= tol, (got, brute)
