"""Scans as the live stack's tracker gets them, made in lockstep: swept, binned twice, de-skewed.

The lockstep bench takes each revolution at one instant on the beams' own grid. Live, the
RPLIDAR emulator (sim/devices/rplidar.py) measures one sample after the other on a grid that
drifts against the beams (the motor a little fast), each from where the robot was at its time
and with the people where they were; the lidar service bins the revolution into beams
(services/lidar/scan_builder.py) and the tracker service de-skews it with the odometry, binning it
again (dompi.deskew), and folds each person in at the time the head passed them. This does the
same from the bench's world states, with the live lidar's noise and dropouts, so a difference the
scan path makes (tracks confirmed late, bodies joined) shows, and repeats, in the lockstep bench.
A revolution starts and ends where the device's angle wraps past 0°, straight ahead as mounted:
someone walking head-on is seen half at the start and half at the end of it, 0.1 s apart.
Not the bytes: the express capsules' angle and range quantisation (1/64°, 1 mm) is applied as
numbers.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from dompi.deskew import deskew, deskewed_beam_times
from dompi.pose_history import PoseHistory
from services.lidar.params import LidarParams as DriverParams
from services.lidar.scan_builder import ScanBuilder
from services.lidar.stream import Revolution
from sim.devices.rplidar import EmulatorParams
from sim.lidar import HIT_NONE, LidarParams, cast_swept, noisy

class LiveScans:
    """``record`` each world step, ``take`` the revolutions completed at each scan step."""

    def __init__(self, static, lidar: LidarParams, rng: np.random.Generator,
                 device: EmulatorParams | None = None):
        self.p = lidar
        self.segments, self.circles = static.segments.reshape(-1, 4), static.circle_array
        d = device or EmulatorParams(rate_hz=lidar.rate_hz, range_min_m=lidar.range_min_m,
                                     range_max_m=lidar.range_max_m)
        self.sps = d.express_sps
        self.deg_per_sample = 360.0 * d.rate_hz * (1.0 + d.speed_error) / d.express_sps
        self.rng = rng
        self.theta0 = float(rng.uniform(0.0, 360.0))
        self.sent = 0
        self.builder = ScanBuilder(DriverParams(beams=lidar.beams, mount_x_m=lidar.mount_x_m,
                                                mount_y_m=lidar.mount_y_m, mount_yaw_rad=lidar.mount_yaw_rad,
                                                range_min_m=lidar.range_min_m, range_max_m=lidar.range_max_m))
        self.history = PoseHistory()
        self.states: deque = deque(maxlen=16)      # (t, x, y, θ unwrapped, people P×3)
        self.t0: float | None = None
        self._pending = (np.zeros(0), np.zeros(0), np.zeros(0, np.int64), np.zeros(0))   # angle, mm, hit, t
        self._whole = False          # a wrap was seen: what follows is a whole revolution

    def record(self, t: float, pose, people: np.ndarray) -> None:
        """The world at ``t``: the robot's pose (its odometry too) and the people (x, y, r)."""
        th = float(pose[2])
        if self.states:
            last = self.states[-1][3]
            th = last + math.remainder(th - last, 2 * math.pi)
        self.states.append((float(t), float(pose[0]), float(pose[1]), th, np.array(people, float)))
        self.history.add(float(t), (float(pose[0]), float(pose[1]), float(pose[2])))
        if self.t0 is None:            # the head has turned a revolution by the first scan
            self.t0 = float(t) - 1.0 / self.p.rate_hz

    def _poses(self, t: np.ndarray) -> np.ndarray:
        """The robot's pose at each time, linear between the recorded steps."""
        ts = [st[0] for st in self.states]
        return np.column_stack([np.interp(t, ts, [st[k] for st in self.states]) for k in (1, 2, 3)])

    def _people(self, t: float) -> np.ndarray:
        """The people at ``t``, linear between the two recorded steps around it."""
        ts = [st[0] for st in self.states]
        i = min(max(int(np.searchsorted(ts, t)), 1), len(ts) - 1) if len(ts) > 1 else 0
        a, b = self.states[max(i - 1, 0)], self.states[i]
        if b[0] <= a[0] or a[4].shape != b[4].shape:
            return b[4]
        f = min(max((t - a[0]) / (b[0] - a[0]), 0.0), 1.0)
        return a[4] + f * (b[4] - a[4])

    def take(self, stamp: float) -> list:
        """The revolutions completed by ``stamp``, each as the tracker service has it: (the
        de-skewed scan, the pose at its stamp, each beam's measurement time, the people the head
        hit). A revolution closes where the device's angle wraps past its 0° (the lidar
        service's RevolutionAssembler), 0.0999 s apart: most takes 0.1 s apart give one, about
        one in 1,400 two; the first, partial one is dropped, as the service drops it."""
        if not self.states:
            return []
        m1 = int(math.floor((stamp - self.t0) * self.sps + 1e-9)) + 1
        if m1 > self.sent:
            self._measure(self.sent, m1)
            self.sent = m1
        out = []
        angle = self._pending[0]
        wraps = np.flatnonzero(angle[1:] < angle[:-1]) + 1 if len(angle) > 1 else np.zeros(0, int)
        lo = 0
        for cut in wraps:
            if self._whole:
                out.append(self._revolution(lo, cut))
            self._whole = True
            lo = cut
        self._pending = tuple(a[lo:] for a in self._pending)
        return out

    def _measure(self, m0: int, m1: int) -> None:
        """Samples m0..m1-1: each cast from the lidar at its time, the people where they were."""
        p = self.p
        ms = np.arange(m0, m1)
        angle = np.mod(self.theta0 + ms * self.deg_per_sample, 360.0)
        times = self.t0 + ms / self.sps
        dist, hit = cast_swept(self._poses(times), np.radians(-angle), self.segments, self.circles,
                               lambda i: self._people(times[i]), (p.mount_x_m, p.mount_y_m, p.mount_yaw_rad))
        ranges, dropout = noisy(dist, self.rng, p)
        bad = dropout | ~np.isfinite(ranges) | (ranges < p.range_min_m) | (ranges > p.range_max_m)
        mm = np.round(np.where(bad, 0.0, ranges) * 1000.0)          # 0: no return, as the device says
        hit = np.where(bad, HIT_NONE, hit)
        self._pending = tuple(np.concatenate((a, b)) for a, b in
                              zip(self._pending, (np.round(angle * 64.0) / 64.0 % 360.0, mm, hit, times)))

    def _revolution(self, lo: int, hi: int):
        angle, mm, hit, times = (a[lo:hi] for a in self._pending)
        rev = Revolution(angle, mm, np.where(mm > 0, 47, 0))
        raw = self.builder.build(rev, float(times[-1]), float(times[-1] - times[0]) + 1.0 / self.sps)
        scan, pose = deskew(raw, self.history)
        return scan, pose, deskewed_beam_times(raw, len(scan.ranges)), np.unique(hit[hit >= 0])
