"""The geometry of the protective field, exact and compiled: how long the robot may keep a
motion before its footprint touches a point, and whether a braking motion meets a moving circle.

Under a constant body twist (v, ω) the robot turns about its instantaneous centre of rotation
(ICR) at (0, v/ω) in its own frame, so every world-fixed point circles that centre the other way
round. The time to contact is the first angle at which that circle enters the footprint
rectangle, divided by ω: no sampling of the sweep, and no swept polygon to build. Straight motion
(ω = 0) is the limit where the point slides along x.

Times are in *requested seconds*: the time the robot would take at the requested twist. Scaling
the command by s keeps the curvature and divides the progress rate by s, which is how the layer
turns a free time into the largest safe speed (``largest_scale``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

INF = math.inf
_TWO_PI = 2.0 * math.pi
STRAIGHT_W = 1e-6      # |ω| below this (rad/s) is straight motion
STILL = 1e-9           # |v| and |ω| both below this: no motion
INSIDE_TOLERANCE_M = 0.005  # inside a circle, motion deeper than this is refused


@njit(cache=True)
def _inside(x, y, x0, x1, h):
    return x0 <= x <= x1 and -h <= y <= h


@njit(cache=True)
def _deepening(x, y, dx, dy, hl, hw):
    """A point in the margin moving by (dx, dy): does it come nearer the body [-hl, hl] ×
    [-hw, hw] (or, inside it, go further in)? Beside a side, that is moving in across it;
    beyond a corner, in towards the corner. (The margin is square, the distance round a corner is not: a robot
    stopped at an angle by a wall, the wall inside its margin's corner, may turn away from it.)"""
    qx, qy = abs(x) - hl, abs(y) - hw
    sx = 1.0 if x >= 0.0 else -1.0
    sy = 1.0 if y >= 0.0 else -1.0
    if qx > 0.0 and qy > 0.0:
        return sx * qx * dx + sy * qy * dy < 0.0
    if qx > qy:
        return sx * dx < 0.0
    return sy * dy < 0.0


@njit(cache=True)
def _entry_angle(x, y, cy, x0, x1, h):
    """The clockwise rotation about (0, cy) after which the point (x, y), now outside the
    rectangle [x0, x1] × [-h, h], first lies on its boundary; inf if its circle misses it."""
    rx, ry = x, y - cy
    rho2 = rx * rx + ry * ry
    a0 = math.atan2(ry, rx)
    best = INF
    for k in range(4):
        for sign in (-1.0, 1.0):
            if k < 2:       # vertical sides x = x0, x1
                ex = x0 if k == 0 else x1
                d = rho2 - ex * ex
                if d < 0.0:
                    continue
                qx, qy = ex, cy + sign * math.sqrt(d)
                if qy < -h or qy > h:
                    continue
            else:           # horizontal sides y = -h, h
                ey = -h if k == 2 else h
                d = rho2 - (ey - cy) * (ey - cy)
                if d < 0.0:
                    continue
                qx, qy = sign * math.sqrt(d), ey
                if qx < x0 or qx > x1:
                    continue
            beta = math.atan2(qy - cy, qx)
            delta = (a0 - beta) % _TWO_PI
            if delta < best:
                best = delta
    return best


@njit(cache=True)
def _turn_reach(v, w, x1, hl, hw):
    """How far from the centre of the turn (v, ω) the body and the margin reach: the far
    corners' circle and the margin (``x1`` - ``hl``); the same for every point of a check."""
    if abs(w) < STRAIGHT_W:
        return INF
    return math.hypot(hl, hw + abs(v / w)) + (x1 - hl)


@njit(cache=True)
def _point_time(x, y, v, w, x0, x1, h, hl, hw, reach):
    """Requested seconds at (v, ω) until the point (robot frame) meets the rectangle
    [x0, x1] × [-h, h] (the footprint inflated by the margin); 0 for a point in the margin that
    the motion takes deeper, the un-inflated footprint's contact time for one it does not.
    ``reach`` is :func:`_turn_reach` of the motion."""
    if abs(w) < STRAIGHT_W:
        if abs(v) < STILL:
            return INF
        dx, dy = -v, 0.0
    else:
        cy = v / w
        if math.hypot(x, y - cy) >= reach:
            # turning about a centre (0, cy): the point keeps its distance to it, and no point of
            # the body is further from it than the far corners, so a point beyond their circle
            # and the margin never comes within the margin of the body (on the spot, cy = 0:
            # past the corners' circle). The margin is square: such a point may still cross
            # its corner, where the body is further than the margin away
            return INF
        dx, dy = w * (y - cy), -w * x   # -ω × (p - ICR): the point's velocity relative to the body
    if _inside(x, y, x0, x1, h):
        if _deepening(x, y, dx, dy, hl, hw):
            return 0.0
        if _inside(x, y, -hl, hl, hw):
            return INF          # inside the body itself and leaving: the body or noise, not an obstacle
        x0, x1, h = -hl, hl, hw  # in the margin, moving along or away: only real contact counts
    if abs(w) < STRAIGHT_W:
        if y < -h or y > h:
            return INF
        if v > 0.0:
            return (x - x1) / v if x >= x1 else INF
        return (x0 - x) / -v if x <= x0 else INF
    if w > 0.0:
        return _entry_angle(x, y, v / w, x0, x1, h) / w
    # ω < 0: mirror in y, which turns it into ω > 0 with the ICR mirrored as well
    return _entry_angle(x, -y, v / -w, x0, x1, h) / -w


@njit(cache=True)
def free_time(xs, ys, v, w, hl, hw, margin):
    """The smallest time to contact over the points, and the index of that point (-1: none)."""
    x0, x1, h = -hl - margin, hl + margin, hw + margin
    reach = _turn_reach(v, w, x1, hl, hw)
    best, arg = INF, -1
    for i in range(xs.shape[0]):
        t = _point_time(xs[i], ys[i], v, w, x0, x1, h, hl, hw, reach)
        if t < best:
            best, arg = t, i
    return best, arg


@njit(cache=True)
def times_to_contact(xs, ys, v, w, hl, hw, margin):
    """Every point's time to contact (for drawing which returns are in the field)."""
    x0, x1, h = -hl - margin, hl + margin, hw + margin
    reach = _turn_reach(v, w, x1, hl, hw)
    out = np.empty(xs.shape[0])
    for i in range(xs.shape[0]):
        out[i] = _point_time(xs[i], ys[i], v, w, x0, x1, h, hl, hw, reach)
    return out


@njit(cache=True)
def largest_scale(t_free, latency, beta):
    """The largest s in [0, 1] with s·latency + s²/(2β) <= t_free: at s times the requested
    twist, running on for ``latency`` and then braking at β (requested seconds per s²), the robot
    stops within the free time."""
    if t_free <= 0.0:
        return 0.0
    if t_free == INF:
        return 1.0
    s = beta * (-latency + math.sqrt(latency * latency + 2.0 * t_free / beta))
    return min(max(s, 0.0), 1.0)


@njit(cache=True)
def _pose_at(v, w, p):
    """The body pose after p requested seconds at (v, ω), from the origin."""
    if abs(w) < STRAIGHT_W:
        return v * p, 0.0, 0.0
    th = w * p
    r = v / w
    return r * math.sin(th), r * (1.0 - math.cos(th)), th


@njit(cache=True)
def _braking_pose(v, w, s, latency, beta, t_stop, t):
    """The body at time t along (v, ω) × s: on for the latency, then braking at beta to rest at
    t_stop; its position and the cosine and sine of its heading."""
    tm = min(t, t_stop)
    if tm <= latency:
        p = s * tm
    else:
        tb = tm - latency
        p = s * latency + s * tb - 0.5 * beta * tb * tb
    bx, by, bth = _pose_at(v, w, p)
    return bx, by, math.cos(bth), math.sin(bth)


@njit(cache=True)
def _circle_gap(ox, oy, c, sn, hl, hw, r):
    """Signed gap from the body (heading cosine c, sine sn) to a circle of radius r whose centre
    is (ox, oy) from the body's centre; < 0 overlapping."""
    lx, ly = c * ox + sn * oy, -sn * ox + c * oy
    qx, qy = abs(lx) - hl, abs(ly) - hw
    return math.hypot(max(qx, 0.0), max(qy, 0.0)) + min(max(qx, qy), 0.0) - r


@njit(cache=True)
def braking_meets_circles(cx, cy, cvx, cvy, cr, cg, v, w, s, latency, beta, hl, hw, dt):
    """Does the body, at s times (v, ω) for ``latency`` and then braking at β to rest, touch a
    circle (centre moving at constant velocity, robot frame at t = 0; radius cr growing by cg per
    second, the reach of an uncertain velocity)? Checked every dt."""
    return first_contact(cx, cy, cvx, cvy, cr, cg, v, w, s, latency, beta, hl, hw, dt, 0.0) < INF


@njit(cache=True)
def first_contact(cx, cy, cvx, cvy, cr, cg, v, w, s, latency, beta, hl, hw, dt, rest_s):
    """When :func:`braking_meets_circles` first touches a circle (s after now); inf if never.
    At rest from t_stop on, the body is still checked against the circles until ``rest_s``."""
    t_stop = latency + s / beta
    n = int(math.ceil(t_stop / dt)) + 1
    # a circle the body is already inside (or within its growth's reach over the braking)
    # blocks only motion that goes deeper into it, as a return inside the margin does: else a
    # person standing close would hold the robot beside them for good. Their own motion towards
    # the body still counts as deeper.
    inside = np.zeros(cx.shape[0])
    for j in range(cx.shape[0]):
        g0 = _circle_gap(cx[j], cy[j], 1.0, 0.0, hl, hw, cr[j])
        inside[j] = g0 if g0 < cg[j] * t_stop else INF
    n_rest = int(math.ceil(max(rest_s - t_stop, 0.0) / dt))
    for k in range(n + 1 + n_rest):
        t = k * dt if k <= n else t_stop + (k - n) * dt
        t = min(t, max(t_stop, rest_s))
        bx, by, c, sn = _braking_pose(v, w, s, latency, beta, t_stop, t)
        for j in range(cx.shape[0]):
            gap = _circle_gap(cx[j] + cvx[j] * t - bx, cy[j] + cvy[j] * t - by, c, sn, hl, hw, cr[j])
            if inside[j] < INF:
                if gap < min(inside[j], 0.0) - INSIDE_TOLERANCE_M or (
                        inside[j] >= 0.0 and gap < inside[j] - INSIDE_TOLERANCE_M and gap < cg[j] * t):
                    return t
            elif gap < cg[j] * t:
                return t
    return INF


@njit(cache=True)
def least_gap(cx, cy, cvx, cvy, cr, v, w, s, latency, beta, hl, hw, dt, until_s):
    """The smallest gap between the body, moving as :func:`braking_meets_circles` has it (then at
    rest), and the circles walked on at their velocities, up to ``until_s``; < 0 overlapping.
    Between two requests someone walks into either way, the one that keeps more room moves away."""
    t_stop = latency + s / beta
    n = int(math.ceil(until_s / dt))
    best = INF
    for k in range(n + 1):
        t = k * dt
        bx, by, c, sn = _braking_pose(v, w, s, latency, beta, t_stop, t)
        for j in range(cx.shape[0]):
            gap = _circle_gap(cx[j] + cvx[j] * t - bx, cy[j] + cvy[j] * t - by, c, sn, hl, hw, cr[j])
            best = min(best, gap)
    return best
