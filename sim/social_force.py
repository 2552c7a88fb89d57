"""Reactive people: the social force model of Helbing & Molnár (1995), with its published values.

Each person accelerates towards their desired velocity (speed v⁰ towards the next waypoint) with
relaxation time τ, and is pushed by a repulsive potential of every other person (and of the
robot) and of every wall:

- person β on α: V(b) = V⁰ e^(−b/σ), b the semi-minor axis of the ellipse through α with foci at
  β and at β's position one step Δt ahead, 2b = √((|r| + |r − v_β Δt e_β|)² − (v_β Δt)²);
  the force is −∇_r V(b), taken numerically;
- walls: U(r) = U⁰ e^(−|r|/R), r from the nearest point of the wall;
- a force from behind (outside the field of view 2φ) counts with weight c;
- the speed is capped at 1.3 v⁰.

τ = 0.5 s, V⁰ = 2.1 m²/s², σ = 0.3 m, Δt = 2 s, U⁰ = 10 m²/s², R = 0.2 m, 2φ = 200°, c = 0.5:
the paper's values. The robot is both one more β (from its centre, with its velocity: people
anticipate where it goes and are pushed round it) and a boundary (its body's nearest point: they
do not walk into it).
"""

from __future__ import annotations

import math

import numpy as np

TAU_S = 0.5
V0 = 2.1
SIGMA_M = 0.3
STEP_S = 2.0
U0 = 10.0
R_WALL_M = 0.2
PHI_RAD = math.radians(100.0)
C_BEHIND = 0.5
MAX_SPEED_FACTOR = 1.3
EPS = 1e-4


def _b(r: np.ndarray, step: np.ndarray) -> np.ndarray:
    """Semi-minor axis of the ellipse for relative positions r (N×2) and β's step v_β·Δt (2,)."""
    a = np.hypot(r[:, 0], r[:, 1])
    c = np.hypot(r[:, 0] - step[0], r[:, 1] - step[1])
    s = float(np.hypot(*step))
    return 0.5 * np.sqrt(np.maximum((a + c) ** 2 - s * s, 1e-12))


def pair_force(r: np.ndarray, v_other: np.ndarray) -> np.ndarray:
    """−∇V(b(r)) for one relative position r = r_α − r_β (2,), by central differences."""
    step = np.asarray(v_other, dtype=np.float64) * STEP_S
    probes = np.array([r + (EPS, 0.0), r - (EPS, 0.0), r + (0.0, EPS), r - (0.0, EPS)])
    v = V0 * np.exp(-_b(probes, step) / SIGMA_M)
    return -np.array([(v[0] - v[1]) / (2 * EPS), (v[2] - v[3]) / (2 * EPS)])


def wall_force(r: np.ndarray) -> np.ndarray:
    """−∇U(|r|) for r from the wall's nearest point to the person."""
    d = float(np.hypot(*r))
    if d < 1e-9:
        return np.zeros(2)
    return (U0 / R_WALL_M) * math.exp(-d / R_WALL_M) * r / d


def weight(direction: np.ndarray, force: np.ndarray) -> float:
    """1 for a force from inside the field of view (the source ahead), c from behind."""
    norm = float(np.hypot(*force))
    if norm < 1e-12:
        return 1.0
    return 1.0 if float(direction @ -force) >= norm * math.cos(PHI_RAD) else C_BEHIND


def nearest_on_segments(p: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """The nearest point of each segment (S×2×2) to p."""
    a, b = segments[:, 0], segments[:, 1]
    ab = b - a
    t = np.clip(((p - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-12), 0.0, 1.0)
    return a + t[:, None] * ab


def nearest_on_rect(p, cx, cy, yaw, hl, hw) -> np.ndarray:
    """The nearest point of an oriented rectangle (its inside included) to p."""
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = p[0] - cx, p[1] - cy
    lx = min(max(c * dx + s * dy, -hl), hl)
    ly = min(max(-s * dx + c * dy, -hw), hw)
    return np.array([cx + c * lx - s * ly, cy + s * lx + c * ly])


def accelerations(pos, vel, desired, box_segments: list[np.ndarray], robot=None,
                  active=None) -> np.ndarray:
    """dv/dt of every person (N×2).

    ``desired`` N×2 desired velocities; ``box_segments`` one S×2×2 array of edges per static box
    (the nearest point of each box repels); ``robot`` (x, y, θ, v, half_length, half_width) or
    None; ``active`` which people react (the rest get zero)."""
    n = len(pos)
    out = np.zeros((n, 2))
    for i in range(n):
        if active is not None and not active[i]:
            continue
        speed = float(np.hypot(*vel[i]))
        e = vel[i] / speed if speed > 1e-6 else (
            desired[i] / max(float(np.hypot(*desired[i])), 1e-9) if np.hypot(*desired[i]) > 1e-6
            else np.zeros(2))
        f = (desired[i] - vel[i]) / TAU_S
        for j in range(n):
            if j == i:
                continue
            r = pos[i] - pos[j]
            if r @ r > 16.0:
                continue
            fij = pair_force(r, vel[j])
            f += weight(e, fij) * fij
        if robot is not None:
            x, y, th, v, hl, hw = robot
            r = pos[i] - np.array([x, y])
            if r @ r < 25.0:
                # as a walker from its centre, so that someone in front is pushed round it
                # rather than only back; as a boundary from its body's nearest point
                fr = pair_force(r, np.array([v * math.cos(th), v * math.sin(th)]))
                f += weight(e, fr) * fr + wall_force(pos[i] - nearest_on_rect(pos[i], x, y, th, hl, hw))
        for segs in box_segments:
            near = nearest_on_segments(pos[i], segs)
            d = np.hypot(*(pos[i] - near).T)
            k = int(np.argmin(d))
            if d[k] < 2.0:
                f += wall_force(pos[i] - near[k])
        out[i] = f
    return out
