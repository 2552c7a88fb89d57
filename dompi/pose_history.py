"""Recent poses by stamp, to know where the robot was when a scan was taken."""

from __future__ import annotations

import bisect
import math
from collections import deque

import numpy as np


class PoseHistory:
    def __init__(self, seconds: float = 2.0):
        self.seconds = seconds
        self.stamps: deque[float] = deque()
        self.poses: deque[tuple] = deque()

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
            return np.array(self.poses[-1])
        t0, t1 = stamps[i - 1], stamps[i]
        a, b = np.array(self.poses[i - 1]), np.array(self.poses[i])
        f = (stamp - t0) / (t1 - t0)
        dth = math.remainder(b[2] - a[2], math.tau)
        return np.array([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * dth])
