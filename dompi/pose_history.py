"""Recent poses by stamp, to know where the robot was when a scan was taken."""

from __future__ import annotations

import bisect
import math
from collections import deque

import numpy as np


class PoseHistory:
    """Poses by stamp. A stamp a little after the newest pose (a scan that arrived before the
    odometry of its last beams) continues at the last two poses' rate for up to ``ahead_s``."""

    def __init__(self, seconds: float = 2.0, ahead_s: float = 0.1):
        self.seconds = seconds
        self.ahead_s = ahead_s
        self.stamps: deque[float] = deque()
        self.poses: deque[tuple] = deque()

    @property
    def newest(self) -> float:
        """The newest pose's stamp (−inf when empty)."""
        return self.stamps[-1] if self.stamps else -float("inf")

    def add(self, stamp: float, pose: tuple) -> None:
        if self.stamps and stamp <= self.stamps[-1]:
            return
        self.stamps.append(stamp)
        self.poses.append(pose)
        while self.stamps and self.stamps[0] < stamp - self.seconds:
            self.stamps.popleft()
            self.poses.popleft()

    def at(self, stamp: float):
        """The pose at ``stamp``, interpolated (heading along the short way round); the nearest
        end outside the history; None when empty."""
        if not self.stamps:
            return None
        stamps = list(self.stamps)
        i = bisect.bisect_left(stamps, stamp)
        if i == 0:
            return np.array(self.poses[0])
        if i >= len(stamps):
            if len(stamps) < 2:
                return np.array(self.poses[-1])
            i = len(stamps) - 1
            stamp = min(stamp, stamps[-1] + self.ahead_s)
        t0, t1 = stamps[i - 1], stamps[i]
        a, b = np.array(self.poses[i - 1]), np.array(self.poses[i])
        f = (stamp - t0) / (t1 - t0)
        dth = math.remainder(b[2] - a[2], math.tau)
        return np.array([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * dth])

    def at_many(self, stamps: np.ndarray) -> np.ndarray | None:
        """:meth:`at` for many stamps at once (N×3); None when empty."""
        if not self.stamps:
            return None
        t = np.fromiter(self.stamps, float, len(self.stamps))
        p = np.array(self.poses, float).reshape(-1, 3)
        stamps = np.asarray(stamps, float)
        if len(t) == 1:
            return np.repeat(p, len(stamps), axis=0)
        heading = p[0, 2] + np.concatenate(([0.0], np.cumsum(np.remainder(np.diff(p[:, 2]) + math.pi,
                                                                          math.tau) - math.pi)))
        # np.interp holds the end values outside the history; past the newest, as at() does
        q = np.column_stack([np.interp(stamps, t, p[:, 0]), np.interp(stamps, t, p[:, 1]),
                             np.interp(stamps, t, heading)])
        late = stamps > t[-1]
        if late.any():
            rate = np.array([p[-1, 0] - p[-2, 0], p[-1, 1] - p[-2, 1], heading[-1] - heading[-2]]) / (t[-1] - t[-2])
            q[late] += np.minimum(stamps[late] - t[-1], self.ahead_s)[:, None] * rate
        return q
