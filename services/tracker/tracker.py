"""Scans to tracks: segment → reject static → fit circles → associate → Kalman filter.

Each track is a ``filterpy.kalman.KalmanFilter`` on the constant-velocity state [x, vx, y, vy]
with white-noise-acceleration Q (``Q_discrete_white_noise``, block size 2) and a measurement
noise R from the circle fit's quality. Association is the Hungarian method
(``scipy.optimize.linear_sum_assignment``) on the Mahalanobis distance of each detection to each
track's position when the detection was measured, gated by χ², a hard distance and the fastest
anyone walks from where the track was last measured; impossible
pairs get a large finite cost (all-inf rows make the solver raise) and are dropped after. A
confirmed track left without a detection takes an unclaimed one just outside its gate in a second
pass (someone who stopped or turned sharply), its velocity's variance raised first. Lifecycle:
tentative until M hits in the last N scans, then confirmed; coasting (predicted, not updated) for
up to ``max_coast_s``, or ``hidden_coast_s`` for a walker whose body the scan cannot see (something
nearer on its beams); then deleted. Ids are unique and never reused.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from filterpy.common import Q_discrete_white_noise
from filterpy.kalman import KalmanFilter
from scipy.optimize import linear_sum_assignment

from dompi.config import load
from dompi.grid import OccupancyGrid
from dompi.msgs import Scan, Track

from .circle_fit import Circle, fit_circle
from .params import TrackerParams
from .segmentation import beams_within, segment
from .free_space import FreeSpaceMemory
from .static_rejection import MapFilter, reject_static

_FAR = 1e6  # the cost of an impossible pairing: finite, so the solver never sees an all-inf row
_ORDER = np.ix_([0, 2, 1, 3], [0, 2, 1, 3])   # filterpy's [x, vx, y, vy] → the message's [x, y, vx, vy]


@dataclass
class _Track:
    id: int
    kf: KalmanFilter
    radius: float
    radius_var: float
    born: float
    last_hit: float
    hits: int = 1
    history: deque = field(default_factory=lambda: deque(maxlen=16))
    seen: deque = field(default_factory=lambda: deque(maxlen=64))    # measured (t, x, y)
    confirmed: bool = False
    static_run: int = 0       # static detections met in a row
    evidence: deque = field(default_factory=lambda: deque(maxlen=10))   # its detections' (hits, frees)
    course_since: float = -math.inf   # motion is judged on centres from here on (a manoeuvre)
    walking: bool = False     # its velocity was reported when it was last measured


def load_params() -> TrackerParams:
    return load().section("tracker", TrackerParams)


class Tracker:
    def __init__(self, params: TrackerParams | None = None, static_map: OccupancyGrid | None = None):
        self.p = params or load_params()
        self.map_filter = MapFilter(static_map) if static_map is not None else None
        self.memory = FreeSpaceMemory(self.p.static_evidence) if self.p.static_evidence.enabled else None
        self.tracks: list[_Track] = []
        self.next_id = 1
        self.last_stamp: float | None = None
        self._origin = (0.0, 0.0)      # where the lidar was for the scan being folded in
        self._motion = {}              # F and Q per scan interval: nearly every scan has the same

    # ------------------------------------------------------------------ detection

    def detect(self, scan: Scan, pose, beam_times: np.ndarray | None = None) -> list[Circle]:
        """Circles of the scan's non-static segments; two segments whose circles overlap are one
        body seen in pieces (split by an occluding edge or dropouts) and are fitted together.
        ``beam_times``: when each beam was measured; a circle's time is its returns' mean."""
        segs = segment(scan, pose, self.p.segmentation)
        segs = reject_static(segs, self.p.static_rejection, self.map_filter)
        groups = [s.points for s in segs]
        beams = [s.indices for s in segs]
        circles = [fit_circle(g, pose[:2], self.p.circle) for g in groups]
        for c, s in zip(circles, segs):
            c.occluded = s.occluded_start or s.occluded_end
        merge = self.p.lifecycle.duplicate_distance_m
        i = 0
        while i < len(circles):
            j = i + 1
            while j < len(circles):
                if math.hypot(circles[i].x - circles[j].x, circles[i].y - circles[j].y) < merge:
                    groups[i] = np.vstack([groups[i], groups.pop(j)])
                    beams[i] = np.concatenate([beams[i], beams.pop(j)])
                    circles.pop(j)
                    circles[i] = fit_circle(groups[i], pose[:2], self.p.circle)
                else:
                    j += 1
            i += 1
        if beam_times is not None:
            for c, b in zip(circles, beams):
                c.time = float(beam_times[b].mean())
        if self.memory is not None:
            turn = self.memory.turn_rate(scan.stamp, pose)
            for c, g in zip(circles, groups):
                if self.memory.ready:
                    c.evidence = self.memory.evidence(g, turn)
                    c.static = self.memory.judge(*c.evidence)
        return circles

    # ------------------------------------------------------------------ filter

    def _new_filter(self, c: Circle) -> KalmanFilter:
        f = self.p.filter
        kf = KalmanFilter(dim_x=4, dim_z=2)
        kf.x = np.array([c.x, 0.0, c.y, 0.0])
        kf.H = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])
        kf.P = np.diag([self._meas_var(c), f.initial_velocity_std_mps ** 2,
                        self._meas_var(c), f.initial_velocity_std_mps ** 2])
        return kf

    def _meas_var(self, c: Circle) -> float:
        """R: the floor, the fit's residual, more for a prior-radius guess, and much more when
        part of the body is hidden (its visible arc, hence the centre, slides as it emerges)."""
        f = self.p.filter
        var = f.measurement_std_m ** 2 + c.residual_m ** 2 + (0.0 if c.fitted else f.unfitted_std_m ** 2)
        return var + (f.occluded_std_m ** 2 if c.occluded else 0.0)

    def _transition(self, dt: float, keep: bool = True):
        """F and Q over ``dt``; kept for the scan interval (nearly every scan has the same), not
        for the odd lags of single detections."""
        if dt in self._motion:
            return self._motion[dt]
        F = np.array([[1, dt, 0, 0], [0, 1, 0, 0], [0, 0, 1, dt], [0, 0, 0, 1]], dtype=float)
        Q = Q_discrete_white_noise(dim=2, dt=dt, var=self.p.filter.accel_std_mps2 ** 2, block_size=2)
        if keep:
            if len(self._motion) > 64:     # irregular stamps: keep the cache small
                self._motion.clear()
            self._motion[dt] = (F, Q)
        return F, Q

    def _predict(self, dt: float) -> None:
        if dt <= 0:
            return
        F, Q = self._transition(dt)
        for t in self.tracks:
            t.kf.predict(F=F, Q=Q)

    def _fold_in(self, t: _Track, d: Circle, before, dt: float, stamp: float,
                 manoeuvre: bool = False) -> None:
        """The filter's update with a detection, at the time it was measured: a spinning head
        passes someone up to a revolution before the scan's stamp, when they were a walking
        step behind where they are at it. Then the track is predicted on to the stamp, as the
        others are. ``before``: its state at the last scan, from which it goes to that time.
        ``manoeuvre``: met outside its gate (they stopped or turned): the velocity's variance
        at the last scan is raised first, so the filter takes the new course in a scan or two
        instead of holding the old one until the next miss."""
        z, R = np.array([d.x, d.y]), np.eye(2) * self._meas_var(d)
        lag = min(max(stamp - d.time, 0.0), dt)
        if lag <= 0.0 and not manoeuvre:
            t.kf.update(z, R=R)
            return
        t.kf.x, t.kf.P = before[0].copy(), before[1].copy()
        if manoeuvre:
            extra = self.p.filter.manoeuvre_velocity_std_mps ** 2
            t.kf.P[1, 1] += extra
            t.kf.P[3, 3] += extra
        if dt - lag > 0.0:
            F, Q = self._transition(dt - lag, keep=False)
            t.kf.predict(F=F, Q=Q)
        t.kf.update(z, R=R)
        if lag > 0.0:
            F, Q = self._transition(lag, keep=False)
            t.kf.predict(F=F, Q=Q)

    # ------------------------------------------------------------------ association

    def _associate(self, detections: list[Circle], stamp: float, dt: float):
        """(track, detection, manoeuvre) pairs, unmatched tracks, unmatched detections. Each
        detection is compared with where the track was when it was measured (up to a
        revolution before the stamp: a walker is a step behind the stamp's prediction there).
        A confirmed track no detection met inside its χ² gate takes, in a second pass, the one
        unclaimed non-static detection within ``manoeuvre_gate_m`` of it, if no other track is
        that near it: someone who stopped or turned sharply walks out of a gate sized for steady
        walking within two scans (1.4 m/s to a standstill is 0.14 m off the prediction a scan,
        and growing), and would otherwise be dropped for a new track that starts from standing,
        while the old one coasts on along the old course."""
        if not self.tracks or not detections:
            return [], list(range(len(self.tracks))), list(range(len(detections)))
        f = self.p.filter
        z = np.array([[d.x, d.y] for d in detections])
        r = np.array([self._meas_var(d) for d in detections])
        lag = np.clip(stamp - np.array([d.time for d in detections]), 0.0, max(dt, 0.0))
        pred = np.array([[t.kf.x[0], t.kf.x[2]] for t in self.tracks])
        vel = np.array([[t.kf.x[1], t.kf.x[3]] for t in self.tracks])
        P = np.array([[t.kf.P[0, 0], t.kf.P[0, 2], t.kf.P[2, 2]] for t in self.tracks])
        dx = z[None, :, 0] - (pred[:, None, 0] - vel[:, None, 0] * lag[None, :])
        dy = z[None, :, 1] - (pred[:, None, 1] - vel[:, None, 1] * lag[None, :])
        # S = H P Hᵀ + R, 2×2 per pair; its inverse written out
        a = P[:, None, 0] + r[None, :]
        b = np.broadcast_to(P[:, None, 1], a.shape)
        c = P[:, None, 2] + r[None, :]
        m2 = (c * dx * dx - 2 * b * dx * dy + a * dy * dy) / (a * c - b * b)
        dist = np.hypot(dx, dy)
        # and no faster than anyone walks from where each track was last measured
        last = np.array([t.seen[-1] for t in self.tracks])
        since = np.maximum(np.array([d.time for d in detections])[None, :] - last[:, None, 0], 0.0)
        jump = np.hypot(z[None, :, 0] - last[:, None, 1], z[None, :, 1] - last[:, None, 2])
        dist = np.where(jump <= f.max_speed_mps * since + f.jump_slack_m, dist, np.inf)
        feasible = (m2 <= f.gate_chi2) & (dist <= f.max_gate_m)
        cost = np.where(feasible, m2, _FAR)
        rows, cols = linear_sum_assignment(cost)
        pairs = [(i, j, False) for i, j in zip(rows, cols) if cost[i, j] < _FAR]
        matched_t = {i for i, _, _ in pairs}
        matched_d = {j for _, j, _ in pairs}
        for i, j in self._manoeuvres(dist, z, vel, detections, matched_t, matched_d):
            pairs.append((i, j, True))
            matched_t.add(i)
            matched_d.add(j)
        return (pairs, [i for i in range(len(self.tracks)) if i not in matched_t],
                [j for j in range(len(detections)) if j not in matched_d])

    def _manoeuvres(self, dist, z, vel, detections, matched_t, matched_d) -> list[tuple[int, int]]:
        """The second pass: (track, detection) pairs with nobody else about (no other track
        near the detection, no other free detection near the track), the detection not behind
        where the track was last measured (a stop ends there, a turn goes off to a side; one
        back along the course is two people walking in a line seen as one, or someone else)."""
        f = self.p.filter
        within = dist <= min(f.manoeuvre_gate_m, f.max_gate_m)
        free = [j for j in range(len(detections)) if j not in matched_d and not detections[j].static]
        out = []
        for i, t in enumerate(self.tracks):     # a confirmed track has been seen at least once
            if i in matched_t or not t.confirmed:
                continue
            near = [j for j in free if within[i, j]]
            if len(near) != 1 or within[:, near[0]].sum() != 1:   # no other track can claim it
                continue
            j = near[0]
            speed = math.hypot(vel[i, 0], vel[i, 1])
            _, sx, sy = t.seen[-1]
            back = -((z[j, 0] - sx) * vel[i, 0] + (z[j, 1] - sy) * vel[i, 1]) / max(speed, 1e-9)
            if speed < self.p.lifecycle.moving_speed_mps or back <= f.manoeuvre_back_m:
                out.append((i, j))
        return out

    # ------------------------------------------------------------------ the step

    def update(self, scan: Scan, pose, stamp: float | None = None,
               beam_times: np.ndarray | None = None) -> list[Track]:
        """Fold in one scan taken at ``pose`` (odom frame); returns the tracks to publish, at
        ``stamp``. ``beam_times``: when each beam was measured (dompi.deskew), None for a scan
        taken at one instant."""
        stamp = scan.stamp if stamp is None else stamp
        self._origin = (float(pose[0]), float(pose[1]))
        dt = 0.0 if self.last_stamp is None else stamp - self.last_stamp
        self.last_stamp = stamp
        before = [(t.kf.x.copy(), t.kf.P.copy()) for t in self.tracks]
        self._predict(dt)
        detections = self.detect(scan, pose, beam_times)
        for d in detections:
            if d.time is None:
                d.time = stamp        # a scan taken at one instant: every return at its stamp
        pairs, unmatched_tracks, unmatched_dets = self._associate(detections, stamp, dt)
        lc = self.p.lifecycle
        for i, j, manoeuvre in pairs:
            t, d = self.tracks[i], detections[j]
            self._fold_in(t, d, before[i], dt, stamp, manoeuvre)
            if manoeuvre:                 # the new course is judged on its own centres
                t.course_since = t.seen[-1][0]
            t.last_hit = stamp
            t.hits += 1
            t.history.append(stamp)
            t.seen.append((d.time, d.x, d.y))
            t.static_run = t.static_run + 1 if d.static else 0
            t.evidence.append(d.evidence if self.memory is not None and self.memory.ready else None)
            # the radius: a running mean, its variance from the spread
            w = lc.radius_smoothing
            t.radius_var = (1 - w) * t.radius_var + w * (d.radius - t.radius) ** 2
            t.radius = (1 - w) * t.radius + w * d.radius
        for j in unmatched_dets:
            d = detections[j]
            t = _Track(self.next_id, self._new_filter(d), d.radius, lc.initial_radius_var_m2, stamp, stamp)
            t.history.append(stamp)
            t.seen.append((d.time, d.x, d.y))
            self.next_id += 1
            self.tracks.append(t)
        scan_period = scan.scan_time if scan.scan_time > 0 else 0.1
        window_s = lc.confirm_window * scan_period + 1e-6
        alive = []
        for t in self.tracks:
            recent = sum(1 for h in t.history if stamp - h < window_s)
            if not t.confirmed and recent >= lc.confirm_hits:
                t.confirmed = True
            coast = stamp - t.last_hit
            if not t.confirmed and coast > window_s:
                continue
            if coast > lc.max_coast_s and (coast > lc.hidden_coast_s or not t.walking
                                           or not self._hidden(t, scan, pose)):
                continue
            alive.append(t)
        self.tracks = self._without_duplicates(alive)
        if self.memory is not None:
            self.memory.add(scan, pose)
        messages = [self._message(t, stamp) for t in self.tracks]
        for t, m in zip(self.tracks, messages):
            if t.last_hit == stamp:       # reported walking when measured: may coast hidden
                t.walking = m.vx != 0.0 or m.vy != 0.0
        return messages

    def _hidden(self, t: _Track, scan: Scan, pose) -> bool:
        """Most of the beams across where the track's body should be returned from nearer than
        its front: someone or something stands between, so not seeing them says nothing."""
        x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
        dx, dy = t.kf.x[0] - x, t.kf.x[2] - y
        rho, r = math.hypot(dx, dy), max(t.radius, 0.05)
        if rho <= r:
            return False
        beams = beams_within(scan, math.atan2(dy, dx) - th, math.asin(r / rho))
        if len(beams) == 0:
            return False                    # outside the scan's field of view: unknown
        ranges = scan.ranges[beams]
        nearer = np.isfinite(ranges) & (ranges < rho - r - self.p.lifecycle.hidden_margin_m)
        return 2 * int(nearer.sum()) > len(beams)

    def _without_duplicates(self, tracks: list[_Track]) -> list[_Track]:
        """Two tracks on one body: keep the older (a confirmed one first), drop the other."""
        keep: list[_Track] = []
        limit = self.p.lifecycle.duplicate_distance_m
        for t in sorted(tracks, key=lambda t: (not t.confirmed, t.born, t.id)):
            if all(math.hypot(t.kf.x[0] - k.kf.x[0], t.kf.x[2] - k.kf.x[2]) >= limit for k in keep):
                keep.append(t)
        return sorted(keep, key=lambda t: t.id)

    def _on_structure(self, t: _Track) -> bool:
        """Its last detections, pooled, stood where the scans never saw through: a body that
        moves steps into space seen empty a moment before; a fit sliding along a wall or round
        a box corner does not, whatever the single detection's count says."""
        if self.memory is None or not self.memory.ready:
            return False           # nothing can be judged yet (the first ``min_span_s``)
        judged = [e for e in t.evidence if e is not None]
        if not judged:
            return True            # met only before the memory could judge: it stands
        return self.memory.judge(sum(h for h, _ in judged), sum(f for _, f in judged))

    def _shows_motion(self, t: _Track, vx: float, vy: float, stamp: float) -> bool:
        """The filter's velocity is trusted once the measured centres of the last
        ``motion_window_s`` show it: a straight-line fit of position against time over at least
        ``motion_min_points`` of them moves ``motion_min_travel_m`` (or ``motion_travel_per_m``
        per metre of range, farther, where the range noise is larger) across their span, more than
        twice the scatter about the fit, in the filter velocity's direction. A static object's
        fit slides back and forth as the view changes (range noise, corners turning in and out
        of sight, a first detection from few points) and does not get there; a person walking
        at 1 m/s does within four scans. After a manoeuvre only the centres since count: the old
        course's would bend the fit off the new one and hide it for most of the window."""
        lc = self.p.lifecycle
        pts = np.array([(tt, px, py) for tt, px, py in t.seen
                        if stamp - tt <= lc.motion_window_s + 1e-9 and tt >= t.course_since])
        if len(pts) < lc.motion_min_points:
            return False
        n = len(pts)                     # sum / n is mean's own arithmetic, without its overhead
        tc = pts[:, 0] - pts[:, 0].sum() / n
        span = float(tc.max() - tc.min())
        denom = float(tc @ tc)
        if span <= 0.0 or denom <= 0.0:
            return False
        xy = pts[:, 1:] - pts[:, 1:].sum(axis=0) / n
        v = (tc @ xy) / denom                                   # least-squares velocity
        travel = float(np.hypot(*v)) * span
        scatter = float(np.sqrt(((xy - tc[:, None] * v) ** 2).sum(axis=1).sum() / n))
        far = math.hypot(pts[-1, 1] - self._origin[0], pts[-1, 2] - self._origin[1])
        need = max(lc.motion_min_travel_m, lc.motion_travel_per_m * far)   # range noise grows
        if travel < need or travel < lc.motion_scatter_factor * scatter:
            return False
        return (v[0] * vx + v[1] * vy) / (np.hypot(*v) * math.hypot(vx, vy)) >= lc.motion_min_agreement

    def _message(self, t: _Track, stamp: float) -> Track:
        x, vx, y, vy = t.kf.x
        structure = self._on_structure(t)
        # coasting, motion is judged as when it was last measured: time without a look at
        # someone is no evidence that they stopped
        if (math.hypot(vx, vy) < self.p.lifecycle.moving_speed_mps or t.static_run
                or structure or not self._shows_motion(t, vx, vy, t.last_hit)):
            vx = vy = 0.0  # standing, on structure, or not shown to move: not reported moving
        return Track(id=t.id, x=float(x), y=float(y), vx=float(vx), vy=float(vy),
                     radius=float(t.radius), radius_var=float(t.radius_var),
                     covariance=t.kf.P[_ORDER], age=float(stamp - t.born),
                     hits=t.hits, confirmed=t.confirmed, structure=structure)
