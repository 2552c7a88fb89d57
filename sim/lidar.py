"""A 2-D lidar like the RPLIDAR A2: ray casting against boxes, circles and pedestrians.

Defaults follow the A2 as we run it: 800 beams a revolution at 10 Hz, 0.15–12 m, Gaussian range
noise with σ = 1 % of the range, and a small chance that a beam returns nothing. Each beam stops at
the nearest surface, so occlusion comes for free. Every call draws the same number of random
values whatever the scene holds, so the noise stream stays aligned between an episode and its
counterfactual without pedestrians. The lockstep bench takes each revolution at one instant
(no motion skew); :func:`swept_scan` measures it beam by beam along a trajectory, as the head does
(the real-time sim's RPLIDAR emulator does the same on the wall clock).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from dompi.config import param
from dompi.msgs import Scan

HIT_NONE = -1
HIT_STATIC = -2  # hit codes >= 0 are pedestrian indices


@dataclass(frozen=True)
class LidarParams:
    beams: int = param(800, ge=8)
    rate_hz: float = param(10.0, gt=0.0)
    range_min_m: float = param(0.15, ge=0.0)
    range_max_m: float = param(12.0, gt=0.0)
    noise_fraction: float = param(0.01, ge=0.0)    # σ of the range noise, as a fraction of range
    dropout_probability: float = param(0.01, ge=0.0, le=1.0)
    mount_x_m: float = param(0.0)                 # lidar position on the robot, body frame
    mount_y_m: float = param(0.0)
    mount_yaw_rad: float = param(0.0)


@njit(cache=True)
def cast_rays(ox, oy, angles, segments, circles, peds):
    """Nearest hit distance and what was hit, per beam from (ox, oy) along world ``angles``.

    ``segments`` S×4 [x0, y0, x1, y1], ``circles`` C×3 and ``peds`` P×3 [x, y, r]; the hit code is
    HIT_NONE, HIT_STATIC or the pedestrian's index.
    """
    n = angles.shape[0]
    dist = np.full(n, np.inf)
    hit = np.full(n, HIT_NONE, dtype=np.int64)
    for i in range(n):
        dx, dy = np.cos(angles[i]), np.sin(angles[i])
        best, code = np.inf, HIT_NONE
        for j in range(segments.shape[0]):
            px, py = segments[j, 0], segments[j, 1]
            ex, ey = segments[j, 2] - px, segments[j, 3] - py
            den = dx * ey - dy * ex
            if den == 0.0:
                continue
            wx, wy = px - ox, py - oy
            t = (wx * ey - wy * ex) / den
            u = (wx * dy - wy * dx) / den
            if t > 0.0 and 0.0 <= u <= 1.0 and t < best:
                best, code = t, HIT_STATIC
        for j in range(circles.shape[0] + peds.shape[0]):
            if j < circles.shape[0]:
                cx, cy, r = circles[j, 0], circles[j, 1], circles[j, 2]
            else:
                k = j - circles.shape[0]
                cx, cy, r = peds[k, 0], peds[k, 1], peds[k, 2]
            wx, wy = cx - ox, cy - oy
            b = wx * dx + wy * dy
            disc = b * b - (wx * wx + wy * wy - r * r)
            if disc < 0.0:
                continue
            t = b - np.sqrt(disc)
            if t > 0.0 and t < best:
                best = t
                code = HIT_STATIC if j < circles.shape[0] else j - circles.shape[0]
        dist[i] = best
        hit[i] = code
    return dist, hit


BEAMS_PER_ORIGIN = 32   # a swept revolution is cast from one origin per express capsule (4 ms)


def cast_swept(poses: np.ndarray, angles: np.ndarray, segments, circles, people_at,
               mount=(0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """Distances and hit codes of beams measured one after the other: beam i along ``angles[i]``
    (lidar frame) from the lidar on a robot at ``poses[i]`` (x, y, θ at its time). Each beam
    turns with the body at its own time; the origin, and ``people_at(i)`` (P×3 [x, y, r] as at
    beam i), are taken once per :data:`BEAMS_PER_ORIGIN` beams (4 ms: 3 mm at 0.8 m/s). What
    the real-time sim's RPLIDAR emulator and the bench's live scans both measure."""
    n = len(angles)
    dist = np.full(n, np.inf)
    hit = np.full(n, HIT_NONE, dtype=np.int64)
    mx, my, myaw = mount
    for lo in range(0, n, BEAMS_PER_ORIGIN):
        hi = min(lo + BEAMS_PER_ORIGIN, n)
        mid = (lo + hi) // 2
        x, y, th = poses[mid]
        c, s = math.cos(th), math.sin(th)
        dist[lo:hi], hit[lo:hi] = cast_rays(x + c * mx - s * my, y + s * mx + c * my,
                                            angles[lo:hi] + poses[lo:hi, 2] + myaw, segments, circles,
                                            people_at(mid))
    return dist, hit


def noisy(dist: np.ndarray, rng: np.random.Generator, p: "LidarParams") -> tuple[np.ndarray, np.ndarray]:
    """The ranges with their Gaussian noise (σ a fraction of the range) and which beams dropped
    out; the same two draws whatever the scene, so the streams stay aligned."""
    ranges = dist + rng.normal(size=len(dist)) * p.noise_fraction * np.where(np.isfinite(dist), dist, 0.0)
    return ranges, rng.random(len(dist)) < p.dropout_probability


class LidarModel:
    """Takes scans of a :class:`~sim.world.World` as :class:`~dompi.msgs.Scan` messages."""

    def __init__(self, params: LidarParams | None = None):
        self.p = params or LidarParams()
        self.angle_increment = 2 * math.pi / self.p.beams
        self.angle_min = -math.pi
        self.beam_angles = self.angle_min + self.angle_increment * np.arange(self.p.beams)

    @property
    def period_s(self) -> float:
        return 1.0 / self.p.rate_hz

    def origin(self, pose) -> tuple[float, float, float]:
        """World position and heading of the lidar on a robot at ``pose``."""
        x, y, th = pose
        c, s = math.cos(th), math.sin(th)
        return (x + c * self.p.mount_x_m - s * self.p.mount_y_m,
                y + s * self.p.mount_x_m + c * self.p.mount_y_m, th + self.p.mount_yaw_rad)

    def scan(self, world, rng: np.random.Generator, stamp: float) -> tuple[Scan, np.ndarray]:
        """One revolution and the per-beam hit codes after noise and dropouts (HIT_NONE where
        the beam returned nothing)."""
        p = self.p
        ox, oy, oth = self.origin(world.robot.pose)
        segments = world.static.segments.reshape(-1, 4)
        peds = np.column_stack([world.crowd.pos, world.crowd.radius]).reshape(-1, 3)
        dist, hit = cast_rays(ox, oy, self.beam_angles + oth, segments,
                              world.static.circle_array, peds)
        ranges, dropout = noisy(dist, rng, p)
        invalid = dropout | ~np.isfinite(ranges) | (ranges < p.range_min_m) | (ranges > p.range_max_m)
        ranges = np.where(invalid, np.inf, ranges).astype(np.float32)
        hit = np.where(invalid, HIT_NONE, hit)
        intensities = np.where(invalid, 0.0, 47.0).astype(np.float32)
        msg = Scan(stamp=stamp, frame_id="laser", angle_min=self.angle_min,
                   angle_increment=self.angle_increment, scan_time=self.period_s,
                   range_min=p.range_min_m, range_max=p.range_max_m,
                   ranges=ranges, intensities=intensities)
        return msg, hit


def swept_scan(pose_at, stamp: float, static, scan_time: float = 0.1, beams: int = 800,
               first_beam: int = 400, peds: np.ndarray | None = None) -> Scan:
    """A noiseless revolution measured one beam after the other, as a clockwise head does: beam
    ``first_beam`` first, then the one below it, the last at ``stamp``; each beam is cast from
    ``pose_at(t)`` (x, y, θ of the lidar) at its own time. For tests of motion de-skew."""
    inc = 2 * math.pi / beams
    scan = Scan(stamp=stamp, ranges=np.zeros(beams, np.float32), scan_time=scan_time,
                time_increment=-scan_time / beams, first_beam=first_beam)
    from dompi.deskew import beam_times

    segments = static.segments.reshape(-1, 4)
    peds = np.zeros((0, 3)) if peds is None else peds
    ranges = np.empty(beams)
    for i, t in enumerate(beam_times(scan)):
        x, y, th = pose_at(t)
        d, _ = cast_rays(x, y, np.array([-math.pi + i * inc + th]), segments, static.circle_array, peds)
        ranges[i] = d[0]
    ranges[(ranges > 12.0) | (ranges < 0.15)] = np.inf
    return Scan(stamp=stamp, ranges=ranges.astype(np.float32), scan_time=scan_time,
                time_increment=-scan_time / beams, first_beam=first_beam,
                range_min=0.15, range_max=12.0)
