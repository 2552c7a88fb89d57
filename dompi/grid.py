"""An occupancy grid: what the simulator rasterises and what costmaps and path search read."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FREE = 0
OCCUPIED = 100


@dataclass
class OccupancyGrid:
    """Cells ``data[row, col]`` cover ``[x0 + col·res, x0 + (col+1)·res) × [y0 + row·res, ...)``.

    Values are 0 (free) to 100 (occupied), as in a ROS OccupancyGrid; rows grow with y.
    """

    origin_x: float
    origin_y: float
    resolution: float
    data: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape

    def world_to_cell(self, x, y):
        """(row, col) indices of world points; may fall outside the grid."""
        col = np.floor((np.asarray(x) - self.origin_x) / self.resolution).astype(np.int64)
        row = np.floor((np.asarray(y) - self.origin_y) / self.resolution).astype(np.int64)
        return row, col

    def cell_centers(self):
        """World x (cols) and y (rows) of every cell centre, as two 1-D arrays."""
        rows, cols = self.data.shape
        xs = self.origin_x + (np.arange(cols) + 0.5) * self.resolution
        ys = self.origin_y + (np.arange(rows) + 0.5) * self.resolution
        return xs, ys

    def occupied_at(self, x, y) -> np.ndarray:
        """Whether world points are in an occupied cell (outside the grid counts as free)."""
        row, col = self.world_to_cell(x, y)
        inside = (row >= 0) & (row < self.data.shape[0]) & (col >= 0) & (col < self.data.shape[1])
        out = np.zeros(np.shape(row), dtype=bool)
        out[inside] = self.data[row[inside], col[inside]] >= OCCUPIED
        return out
