"""The safety layer: the latest scan (and, optionally, tracks) against a requested (v, ω).

Pure: no Zenoh, no clock of its own. The base bridge runs it on every command it sends and on
every scan; the lockstep bench runs it between the planner and the simulated robot. What it
guarantees is the property in tests/safety: from the command it returns, a robot that runs on
for the configured latency and then brakes at the configured deceleration stops before its
footprint, grown by the margin, reaches any return of the scan it was given.

Actions, strongest last:
- ``clear``: sent as requested;
- ``slowdown``: a return inside the warning field; |v| capped (Nav2 ``slowdown``);
- ``approach``: a return or a person inside the protective field of the requested speed; the
  largest speed along the same curvature whose field is clear (Nav2 ``approach``, sized from
  braking instead of a fixed time);
- ``stop``: nothing along the requested motion is safe, or the robot's present motion cannot
  stop before a return (not one of someone walking in whom a stop would not keep off); where
  the requested speed alone, straight, is safe, that is sent instead (``approach``, "straight
  only"), so a robot that stopped facing a wall can back off;
  else where its turn alone, on the spot, is safe, that ("turn only"); the same where the arc
  is let through only at a crawl slower than ``moving_speed_mps`` (standing, to the robot);
- ``no_scan``: no valid scan within the timeout (stop, or creep if configured).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import ConvexHull

from ..msgs import SAFETY_ACTIONS, SAFETY_LIMITING
from ..planning import Footprint

from . import field as fld
from .params import SafetyParams

ACTIONS, LIMITING = SAFETY_ACTIONS, SAFETY_LIMITING


@dataclass
class Decision:
    v: float
    w: float
    action: str
    reason: str = ""
    requested: tuple = (0.0, 0.0)
    free_time_s: float = math.inf          # requested seconds to the first contact
    trigger: np.ndarray | None = None      # robot-frame point (x, y) that limited, if any
    velocity: tuple = (0.0, 0.0)           # the robot's measured (v, ω) when it was decided

    @property
    def limited(self) -> bool:
        return self.action in LIMITING

    @property
    def quick_stop(self) -> bool:
        """Ask the chassis for its quick-stop ramp: the layer limits and the robot must slow
        down to obey (the ramp works both ways, so not when it is slower than the limit)."""
        if not self.limited:
            return False
        if self.action in ("stop", "no_scan"):
            return True
        return abs(self.v) < abs(self.velocity[0]) - 0.01 or abs(self.w) < abs(self.velocity[1]) - 0.02


@dataclass
class SafetyCounters:
    scans: int = 0
    bad_scans: int = 0          # absurd scans: too few valid beams, a beam grid that is not 360°
    old_scans: int = 0          # out of order or duplicate stamps
    checks: int = 0
    clear: int = 0
    slowdown: int = 0
    approach: int = 0
    stop: int = 0
    no_scan: int = 0
    off: int = 0
    last_bad: str = field(default="")


def _rotate_into(xs, ys, src, dst):
    """Points in the body frame at pose ``src`` re-expressed in the body frame at pose ``dst``
    (both in one fixed frame): the ego motion since the scan."""
    c0, s0 = math.cos(src[2]), math.sin(src[2])
    wx, wy = src[0] + c0 * xs - s0 * ys, src[1] + s0 * xs + c0 * ys
    dx, dy = wx - dst[0], wy - dst[1]
    c1, s1 = math.cos(dst[2]), math.sin(dst[2])
    return c1 * dx + s1 * dy, -s1 * dx + c1 * dy


class SafetyLayer:
    """Feed it scans (``on_scan``) and tracks (``on_tracks``); ask it for every command (``limit``)."""

    def __init__(self, params: SafetyParams, footprint: Footprint | None = None):
        self.p = params
        self.footprint = footprint or Footprint()       # robot.footprint, as the services load it
        self.hl, self.hw = self.footprint.half_length, self.footprint.half_width
        self.counters = SafetyCounters()
        self._xs = np.zeros(0)
        self._ys = np.zeros(0)
        self._scan_stamp = -math.inf
        self._scan_pose = None
        self._tracks = np.zeros((0, 6))        # x, y, vx, vy, radius, radius growth (m/s), fixed frame
        self._tracks_stamp = -math.inf

    # ------------------------------------------------------------------ inputs

    def on_scan(self, scan, pose=None) -> bool:
        """Take a scan (robot frame, ``scan.stamp``) taken at ``pose`` (x, y, θ in the fixed
        frame; None: where the robot is when asked). False, counted, when it is unusable."""
        c = self.counters
        if scan.stamp <= self._scan_stamp:
            c.old_scans += 1
            return False
        r = np.asarray(scan.ranges, dtype=np.float64)
        n = len(r)
        coverage = n * abs(scan.angle_increment)
        if n == 0 or not 0.9 * 2 * math.pi <= coverage <= 1.1 * 2 * math.pi:
            c.bad_scans += 1
            c.last_bad = f"{n} beams of {scan.angle_increment:.4g} rad do not make one revolution"
            return False
        valid = np.isfinite(r) & (r >= scan.range_min) & (r <= scan.range_max)
        if valid.sum() < self.p.min_valid_fraction * n:
            c.bad_scans += 1
            c.last_bad = f"{int(valid.sum())} of {n} beams valid"
            return False
        angles = scan.angle_min + scan.angle_increment * np.flatnonzero(valid)
        self._xs, self._ys = r[valid] * np.cos(angles), r[valid] * np.sin(angles)
        self._scan_stamp = scan.stamp
        self._scan_pose = None if pose is None else tuple(float(q) for q in pose)
        c.scans += 1
        return True

    def on_tracks(self, tracks, stamp: float) -> None:
        """People (``Track`` records in the fixed frame the poses are in)."""
        tp = self.p.tracks
        rows = []
        for t in tracks:
            if tp.confirmed_only and not t.confirmed:
                continue
            vx, vy = t.vx, t.vy
            speed = math.hypot(vx, vy)
            if speed > tp.max_speed_mps:
                vx, vy = vx * tp.max_speed_mps / speed, vy * tp.max_speed_mps / speed
            cov = np.asarray(t.covariance, dtype=np.float64)
            pos_sigma = math.sqrt(max(cov[0, 0], cov[1, 1], 0.0))
            vel_sigma = math.sqrt(max(cov[2, 2], cov[3, 3], 0.0))
            grow_r = min(tp.sigmas * pos_sigma, tp.max_position_growth_m)
            grow_v = min(tp.sigmas * vel_sigma, tp.max_growth_mps)
            rows.append((t.x, t.y, vx, vy, t.radius + tp.padding_m + grow_r, grow_v))
        self._tracks = np.array(rows, dtype=np.float64).reshape(-1, 6)
        self._tracks_stamp = stamp

    def points(self, pose=None) -> tuple[np.ndarray, np.ndarray]:
        """The latest scan's returns in the body frame at ``pose`` (robot frame at the scan
        when either pose is unknown)."""
        if pose is None or self._scan_pose is None:
            return self._xs, self._ys
        return _rotate_into(self._xs, self._ys, self._scan_pose, pose)

    # ------------------------------------------------------------------ the check

    @property
    def latency_s(self) -> float:
        return self.p.command_period_s + self.p.actuator_delay_s

    def _beta(self, v: float, w: float) -> float:
        """Braking in requested seconds per s² along the motion (v, ω): the tighter of the linear
        and the yaw deceleration."""
        b = math.inf
        if abs(v) > 0.0:
            b = self.p.brake_decel_mps2 / abs(v)
        if abs(w) > 0.0:
            b = min(b, self.p.brake_yaw_decel_rps2 / abs(w))
        return b

    def limit(self, v: float, w: float, now: float, pose=None, velocity=(0.0, 0.0)) -> Decision:
        """The command to send for the request (v, ω) at time ``now`` (the scans' clock), the robot
        at ``pose`` (fixed frame; None: where the latest scan was taken) moving at ``velocity``."""
        d = self._limit(float(v), float(w), now, pose, velocity)
        d.velocity = (float(velocity[0]), float(velocity[1]))
        self.counters.checks += 1
        setattr(self.counters, d.action, getattr(self.counters, d.action) + 1)
        return d

    def _limit(self, v, w, now, pose, velocity) -> Decision:
        p = self.p
        req = (v, w)
        if not p.enabled:
            return Decision(v, w, "off", requested=req)
        age = now - self._scan_stamp
        if age > p.scan_timeout_s:
            why = "no scan yet" if self._scan_stamp == -math.inf else f"newest scan {age:.2f} s old"
            if p.timeout_action == "creep" and abs(v) > p.creep_speed_mps:
                k = p.creep_speed_mps / abs(v)
                return Decision(v * k, w * k, "no_scan", why + ": creeping", requested=req)
            if p.timeout_action == "creep":
                return Decision(v, w, "no_scan", why + ": creeping", requested=req)
            return Decision(0.0, 0.0, "no_scan", why, requested=req)
        if abs(v) < fld.STILL and abs(w) < fld.STILL:
            return Decision(0.0, 0.0, "clear", requested=req)
        xs, ys = self.points(pose)
        lat = self.latency_s
        people = self._people_now(pose, now)    # once per check: every test below reads them
        # the present motion first: a robot still fast towards a return must stop whatever it asks
        mv, mw = float(velocity[0]), float(velocity[1])
        if abs(mv) > p.moving_speed_mps or abs(mw) > 2 * p.moving_speed_mps:
            nxs, nys = self._without_walking_in(xs, ys, people)
            t_now, i_now = fld.free_time(nxs, nys, mv, mw, self.hl, self.hw, p.margin_m)
            if fld.largest_scale(t_now, lat, self._beta(mv, mw)) < 1.0:
                return Decision(0.0, 0.0, "stop", f"present motion ({mv:.2f} m/s, {mw:.2f} rad/s) "
                                f"cannot stop before a return", requested=req, free_time_s=t_now,
                                trigger=self._point(nxs, nys, i_now))
        t_free, i_free = fld.free_time(xs, ys, v, w, self.hl, self.hw, p.margin_m)
        beta = self._beta(v, w)
        s = fld.largest_scale(t_free, lat, beta)
        action, reason, trigger = "clear", "", None
        if s < 1.0:
            action, trigger = "approach", self._point(xs, ys, i_free)
            reason = f"return {self._dist(trigger):.2f} m away in the protective field"
        s_people = self._people_scale(v, w, s, beta, people)
        if s_people < s:
            s, action, reason, trigger = s_people, "approach", "a tracked person in the protective field", None
        if p.warning.enabled and t_free < p.warning.time_s and s * abs(v) > p.warning.speed_mps:
            s = p.warning.speed_mps / abs(v)
            if action == "clear":
                action, trigger = "slowdown", self._point(xs, ys, i_free)
                reason = f"return {self._dist(trigger):.2f} m away in the warning field"
        # the arc refused, or let through only at a crawl that is standing still (slower than
        # the layer's own line for rest): its speed alone, or its turn alone, where more of
        # either is safe; else the crawl, or a stop
        crawl = s * abs(v) < p.moving_speed_mps and s * abs(w) < 2 * p.moving_speed_mps
        if action == "approach" and (s <= 1e-3 or crawl):
            both = abs(v) >= fld.STILL and abs(w) >= fld.STILL
            line = self._alone(xs, ys, v, 0.0, lat, people) if both else 0.0
            if line > max(s, 1e-3):
                return Decision(v * line, 0.0, "approach", f"{reason}; straight only",
                                requested=req, free_time_s=t_free, trigger=trigger)
            turn = self._alone(xs, ys, 0.0, w, lat, people) if both else 0.0
            if turn > max(s, 1e-3):
                return Decision(0.0, w * turn, "approach", f"{reason}; turn only",
                                requested=req, free_time_s=t_free, trigger=trigger)
            if s <= 1e-3:
                action, s = "stop", 0.0
        return Decision(v * s, w * s, action, reason, requested=req, free_time_s=t_free, trigger=trigger)

    def _people_now(self, pose, now):
        """The tracked people within 10 m, in the robot frame at ``pose`` and time ``now``: the
        circles' centres, velocities, radii and growth (m/s); None when there are none to use."""
        tp = self.p.tracks
        if not tp.enabled or not len(self._tracks) or pose is None \
                or now - self._tracks_stamp > tp.max_age_s:
            return None
        tr = self._tracks
        dt = max(now - self._tracks_stamp, 0.0)
        c, sn = math.cos(pose[2]), math.sin(pose[2])
        wx, wy = tr[:, 0] + tr[:, 2] * dt - pose[0], tr[:, 1] + tr[:, 3] * dt - pose[1]
        cx, cy = c * wx + sn * wy, -sn * wx + c * wy
        cvx, cvy = c * tr[:, 2] + sn * tr[:, 3], -sn * tr[:, 2] + c * tr[:, 3]
        near = np.hypot(cx, cy) < 10.0
        if not near.any():
            return None
        return cx[near], cy[near], cvx[near], cvy[near], tr[near, 4], tr[near, 5]

    def _without_walking_in(self, xs, ys, people):
        """The returns less those of a person walking (faster than ``tracks.walking_speed_mps``)
        who would walk into the robot standing still within ``tracks.escape_horizon_s``. For
        them stopping is no refuge, only a wait to be walked into: the present-motion check
        leaves them to the check of the people, which judges their motion and lets an escape
        through. Static returns, and people a stop keeps clear of, still stop the robot."""
        if people is None or not len(xs):
            return xs, ys
        tp, lat = self.p.tracks, self.latency_s
        cx, cy, cvx, cvy, cr, cg = people
        drop = []
        for j in np.flatnonzero(np.hypot(cvx, cvy) > tp.walking_speed_mps):
            one = slice(j, j + 1)
            if fld.first_contact(cx[one], cy[one], cvx[one], cvy[one], cr[one], cg[one], 0.0, 0.0,
                                 0.0, lat, 1.0, self.hl, self.hw, 0.02, tp.escape_horizon_s) < math.inf:
                drop.append(j)
        if not drop:
            return xs, ys
        d = np.hypot(xs[:, None] - cx[None, drop], ys[:, None] - cy[None, drop])
        keep = ~(d < cr[None, drop] + self.p.margin_m).any(axis=1)
        return xs[keep], ys[keep]

    def _alone(self, xs, ys, v, w, lat, people):
        """Where the requested arc is refused: how far its speed alone, straight (w = 0), or
        its turn alone, on the spot (v = 0), is safe (0: not at all). A robot that stopped
        facing a wall and asks to back off turning, which swings a corner at it, may still
        back off straight; one stopped at an angle beside a wall that asks to drive on
        straightening up may still straighten up on the spot. Refused the arc for good, it
        would stand there for good."""
        t_free, _ = fld.free_time(xs, ys, v, w, self.hl, self.hw, self.p.margin_m)
        beta = self._beta(v, w)
        scale = fld.largest_scale(t_free, lat, beta)
        return self._people_scale(v, w, scale, beta, people) if scale > 1e-3 else 0.0

    def _people_scale(self, v, w, s_max, beta, people) -> float:
        """The largest scale up to ``s_max`` at which braking meets no predicted person; 0 (stop,
        and let them pass) when even an immediate stop would."""
        tp = self.p.tracks
        if people is None or s_max <= 0.0:
            return s_max
        margin = self.p.margin_m * min(1.0, abs(v) / tp.margin_full_speed_mps)
        cx, cy, cvx, cvy, cr, cg = people
        args = (cx, cy, cvx, cvy, cr + margin, cg)
        lat, hl, hw, step = self.latency_s, self.hl, self.hw, 0.02

        def meets(scale):
            return fld.braking_meets_circles(*args, v, w, scale, lat, beta, hl, hw, step)

        if not meets(s_max):
            return s_max
        lo, hi = 0.0, s_max
        if meets(lo):
            # even stopping now, they walk into the robot: a request that puts that contact off
            # (backing or stepping away from them) is an escape, not a push; so is one that,
            # kept up (slowing to rest over the horizon), keeps more room to everyone than
            # standing would: one who comes from behind faster than the robot is outrun by
            # neither, only left by a turn that goes on. Anything else stops.
            horizon = tp.escape_horizon_s
            t_stop = fld.first_contact(*args, v, w, 0.0, lat, beta, hl, hw, step, horizon)
            t_go = fld.first_contact(*args, v, w, s_max, lat, beta, hl, hw, step, horizon)
            if t_go > t_stop + step:
                return s_max
            walk = args[:5]
            kept = fld.least_gap(*walk, v, w, s_max, lat, s_max / horizon, hl, hw, step, horizon)
            still = fld.least_gap(*walk, v, w, 0.0, lat, beta, hl, hw, step, horizon)
            if kept > still + tp.escape_room_m:
                return s_max
            # no sooner and no nearer than standing (someone faster from behind, passing
            # close): standing would only wait for them, driving on gains time to turn away
            return s_max if t_go >= t_stop and kept >= still else 0.0
        for _ in range(8):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if not meets(mid) else (lo, mid)
        return lo

    @property
    def scan_stamp(self) -> float:
        return self._scan_stamp

    def triggers(self, v: float, w: float, pose=None) -> np.ndarray:
        """The returns (robot frame, K×2) inside the protective or warning field of (v, ω)."""
        xs, ys = self.points(pose)
        if not len(xs) or (v == 0.0 and w == 0.0):
            return np.zeros((0, 2))
        t = fld.times_to_contact(xs, ys, v, w, self.hl, self.hw, self.p.margin_m)
        horizon = self.latency_s + 1.0 / (2 * self._beta(v, w))
        if self.p.warning.enabled:
            horizon = max(horizon, self.p.warning.time_s)
        inside = t < horizon
        return np.column_stack([xs[inside], ys[inside]])

    def field_outline(self, v: float, w: float, horizon_s: float | None = None) -> np.ndarray:
        """The protective field of (v, ω) as a closed robot-frame polyline, for viewing: the
        inflated footprint at the start, swept along the motion over the stopping progress."""
        m = self.p.margin_m
        hl, hw = self.hl + m, self.hw + m
        beta = self._beta(v, w) if (v or w) else math.inf
        t = horizon_s if horizon_s is not None else (
            self.latency_s + (1.0 / (2 * beta) if math.isfinite(beta) else 0.0))
        corners = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]])
        poses = [fld._pose_at(v, w, t * k / 8) for k in range(9)]
        pts = []
        for x, y, th in poses:
            c, s = math.cos(th), math.sin(th)
            pts.append(corners @ np.array([[c, s], [-s, c]]) + (x, y))
        return _hull(np.vstack(pts))

    @staticmethod
    def _point(xs, ys, i):
        return None if i < 0 else np.array([xs[i], ys[i]])

    @staticmethod
    def _dist(pt) -> float:
        return float(math.hypot(pt[0], pt[1])) if pt is not None else math.inf

    def warm_up(self) -> None:
        """Compile the kernels before the first command needs them."""
        xs, ys = np.array([1.0, -1.0]), np.array([0.0, 0.5])
        for v, w in ((0.5, 0.0), (0.5, 0.5), (0.0, -0.5)):
            fld.free_time(xs, ys, v, w, self.hl, self.hw, self.p.margin_m)
            fld.times_to_contact(xs, ys, v, w, self.hl, self.hw, self.p.margin_m)
            fld.braking_meets_circles(xs, ys, xs, ys, np.ones(2), np.ones(2), v, w, 1.0, 0.1, 3.0,
                                      self.hl, self.hw, 0.02)
        fld.largest_scale(1.0, 0.1, 3.0)
        self.field_outline(0.5, 0.5)



def _hull(pts: np.ndarray) -> np.ndarray:
    """The closed convex hull of the swept corners (an arc's swept field is close to convex)."""
    ring = pts[ConvexHull(pts).vertices]
    return np.vstack([ring, ring[:1]])
