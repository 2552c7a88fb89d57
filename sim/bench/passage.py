"""Is there a way past? The test behind the *frozen time* metric.

A robot that stands still while people block its way is right to; one that stands while a
passage it fits through is open is frozen (the "freezing robot problem", Trautman & Krause 2010).
The passage test: on a 0.1 m grid of the static map with every person's disc added, the cells
whose distance to anything is more than half the robot's width plus ``MARGIN_M``; the way is
open when the robot's cell and the goal's are in one connected part of them.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

RESOLUTION_M = 0.1
MARGIN_M = 0.10        # the safety layer's margin: what "fits through" leaves each side
SNAP_M = 0.6           # the robot (or goal) may stand this close to the way out


class PassageCheck:
    def __init__(self, static, half_width_m: float):
        grid = static.occupancy_grid(RESOLUTION_M)
        self.grid = grid
        self.occupied = grid.data > 0
        self.need = half_width_m + MARGIN_M
        rows, cols = self.occupied.shape
        ys = grid.origin_y + (np.arange(rows) + 0.5) * grid.resolution
        xs = grid.origin_x + (np.arange(cols) + 0.5) * grid.resolution
        self.gx, self.gy = np.meshgrid(xs, ys)

    def _labels_near(self, labels, x, y) -> set[int]:
        near = np.hypot(self.gx - x, self.gy - y) <= SNAP_M
        return set(np.unique(labels[near & (labels > 0)]).tolist())

    def open(self, robot_xy, goal_xy, people: np.ndarray) -> bool:
        """``people`` P×3 (x, y, radius)."""
        occ = self.occupied.copy()
        for x, y, r in people:
            occ |= np.hypot(self.gx - x, self.gy - y) <= r
        clearance = ndimage.distance_transform_edt(~occ) * self.grid.resolution
        labels, _ = ndimage.label(clearance > self.need)
        return bool(self._labels_near(labels, *robot_xy) & self._labels_near(labels, *goal_xy))
