"""Was the space where a detection stands seen empty a moment ago? Static structure without a map.

A person stands where the lidar looked through to something farther not long before; a wall, a
box or a pillar was hit every time it was in view. The last few de-skewed scans are kept with
their poses; each of a detection's points is looked up in them: a beam (or either neighbour)
that returned near the point's distance is a *hit*; every beam within an angle of it passing
beyond it (or returning nothing) is *free*; a nearer return hides it (no evidence). The angle is
how far the two scans' headings may disagree: ``free_angle_deg`` always (a beam or two), and,
while the robot turns, the turn rates of both times ``timing_error_s`` (how far the odometry's
clock may be off the scan's: turning at 1.5 rad/s, 20 ms puts a scan 1.7° off, one way in a
left turn and the other in a right). Beyond it, a face seen at a grazing angle, or a box's
corner, lands where the other scan's beams passed it by, and walks (15 ms of odometry lag made a
box's corner walk at 1.5 m/s: tests/tracker/test_static_while_driving.py); a fixed wide angle
instead kept a person who starts walking after standing "structure" a scan longer. A detection with
enough observations and few free ones (``max_free_fraction``) is static, and a track whose
last detections, pooled, are static reports no velocity (tracker.py): it stands, as a pillar
or a person standing still does, and nothing predicts it walking into the robot's way. The
visibility test ("was it seen free before?") is the classic ray-casting test for dynamic points;
it needs no map and holds while the robot drives and turns, as long as the scans are de-skewed.

The memory spans ``window_s`` (4 s), not a moment: a piece of wall coming out from behind a box
or a pillar as the robot drives by has been hidden for a while, and only looks from before it
was hidden judge it (with 1.5 s, the live slalom confirmed such pieces "walking" along the wall
in most drives; with 4 s, none in ten). A long memory is kinder to slow walkers too: a body
0.6 m across at 0.3 m/s leaves the spot it stands on within 2 s, well inside the window.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from numba import njit

from dompi.msgs import Scan

from .params import StaticEvidenceParams

# Scans further apart than this (a stream that stalled) say nothing about the turn rate now.
TURN_RATE_MAX_GAP_S = 1.0


@njit(cache=True)
def _evidence(points, poses, ranges, starts, counts, a0s, incs, turns, turn_rps, free_angle,
              timing_error, tol_m, tol_fraction, max_range):
    """(hits, frees) of ``points`` (N×2) over the scans packed by :meth:`FreeSpaceMemory._packed`:
    per scan, the beam nearest each point's bearing and its neighbours within the angle."""
    hits = frees = 0
    for s in range(poses.shape[0]):
        n, base, inc = counts[s], starts[s], incs[s]
        angle = free_angle + timing_error * (abs(turn_rps) + abs(turns[s]))
        k = max(1, math.ceil(angle / inc - 1e-6))   # the increment is a float32
        for q in range(points.shape[0]):
            dx, dy = points[q, 0] - poses[s, 0], points[q, 1] - poses[s, 1]
            d = math.hypot(dx, dy)
            bearing = math.atan2(dy, dx) - poses[s, 2]
            i = int(math.floor(((bearing - a0s[s]) % (2 * math.pi)) / inc + 0.5))
            tol = tol_m + tol_fraction * d
            hit = False
            for j in range(-1, 2):
                if abs(ranges[base + (i + j) % n] - d) <= tol:
                    hit = True
            if hit:
                hits += 1
                continue
            if not d < max_range:
                continue
            free = True
            for j in range(-k, k + 1):
                if not ranges[base + (i + j) % n] > d + tol:
                    free = False
                    break
            if free:
                frees += 1
    return hits, frees


class FreeSpaceMemory:
    def __init__(self, p: StaticEvidenceParams):
        self.p = p
        # (stamp, pose, ranges, angle_min, angle_increment, turn rate)
        self.scans: deque[tuple[float, np.ndarray, np.ndarray, float, float, float]] = deque()
        self._pack = None       # the scans as arrays for _evidence, made again after each add

    def turn_rate(self, stamp: float, pose) -> float:
        """The robot's turn rate (rad/s) since the last scan remembered, 0 without one."""
        if not self.scans:
            return 0.0
        t0, p0 = self.scans[-1][0], self.scans[-1][1]
        dt = stamp - t0
        if not 0.0 < dt <= TURN_RATE_MAX_GAP_S:
            return 0.0
        return math.remainder(float(pose[2]) - float(p0[2]), 2 * math.pi) / dt

    def add(self, scan: Scan, pose) -> None:
        """Remember a scan (robot frame at ``pose``, odom) once its detections were judged."""
        r = np.where(np.isfinite(scan.ranges), scan.ranges, np.inf).astype(np.float64)
        turn = self.turn_rate(scan.stamp, pose)
        self.scans.append((scan.stamp, np.asarray(pose, float), r, scan.angle_min, scan.angle_increment,
                           turn))
        while self.scans and self.scans[0][0] < scan.stamp - self.p.window_s:
            self.scans.popleft()
        self._pack = None

    def evidence(self, points: np.ndarray, turn_rps: float = 0.0) -> tuple[int, int]:
        """(hits, frees) over the remembered scans for these odom points (N×2), seen in a scan
        taken while the robot turned at ``turn_rps``. A beam (or either neighbour) returning
        within the tolerance of a point's distance is a hit; every beam within the angle passing
        beyond it, a free look (within ``max_range_m``)."""
        if not self.scans:
            return 0, 0
        p = self.p
        points = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
        return _evidence(points, *self._packed(), float(turn_rps), math.radians(p.free_angle_deg),
                         p.timing_error_s, p.tolerance_m, p.tolerance_fraction, p.max_range_m)

    def _packed(self) -> tuple:
        """The remembered scans as arrays: poses (S×3), every scan's ranges end to end, where
        each starts and how many, and per scan its first angle, increment and turn rate."""
        if self._pack is None:
            _, poses, ranges, a0s, incs, turns = zip(*self.scans)
            counts = np.array([len(r) for r in ranges], dtype=np.int64)
            starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
            self._pack = (np.array(poses, dtype=np.float64), np.concatenate(ranges), starts, counts,
                          *(np.array(v, dtype=np.float64) for v in (a0s, incs, turns)))
        return self._pack

    @property
    def ready(self) -> bool:
        """Enough remembered, over long enough, to tell structure from a body. A body that was
        there from the first scan on was never seen elsewhere: judged too early, a person
        walking slowly at start-up would be structure until they stepped out of their own
        footprint."""
        return (len(self.scans) >= self.p.min_scans
                and self.scans[-1][0] - self.scans[0][0] >= self.p.min_span_s)

    def judge(self, hits: int, frees: int) -> bool:
        """Static: enough looks, and almost none of them saw through."""
        seen = hits + frees
        return seen >= self.p.min_observations and frees <= self.p.max_free_fraction * seen

    def is_static(self, points: np.ndarray) -> bool:
        return self.ready and self.judge(*self.evidence(points))
