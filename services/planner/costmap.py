"""The local costmap: a rolling window around the robot, built from scans, with an inflation field.

Each scan marks the cells its returns fall in and clears the cells its beams cross (ray tracing);
a beam with no return clears up to ``raytrace_range_m`` (Nav2's ``inf_is_valid``) and marks
nothing. The static map, when known, is laid
underneath. Instead of Nav2's inflated cost values the critics read a distance field: metres from
each cell to the nearest lethal cell (scipy's Euclidean distance transform), which the obstacle
critic turns into collision, critical and repulsion costs against the footprint.

Option ``clear_moving_tracks``: returns within a moving track's radius are not marked, so a walking
person is left to the dynamic-obstacle critic instead of being frozen into the map.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.ndimage import distance_transform_edt

from dompi.grid import OCCUPIED, OccupancyGrid
from dompi.msgs import Scan, Track

from .params import CostmapParams


@njit(cache=True)
def _raytrace(grid, x0, y0, res, sx, sy, hx, hy, valid, skip):
    """Clear each beam's cells from the sensor (sx, sy) to its end (hx, hy), then mark the hit
    cells. Clearing first, as Nav2 does: a neighbouring beam must not erase a return of the same
    scan that lies in a cell it passes."""
    n = grid.shape[0]
    for i in range(hx.shape[0]):
        if not valid[i]:
            continue
        dx, dy = hx[i] - sx, hy[i] - sy
        steps = int(math.sqrt(dx * dx + dy * dy) / (0.5 * res))
        inside = False
        for s in range(steps):
            f = s / max(steps, 1)
            c = int(math.floor((sx + f * dx - x0) / res))
            r = int(math.floor((sy + f * dy - y0) / res))
            if 0 <= r < n and 0 <= c < n:
                grid[r, c] = 0
                inside = True
            elif inside:
                # out of the window again: a cell index only moves one way along a beam (each
                # step's arithmetic is monotone in s), so no later step comes back in
                break
    for i in range(hx.shape[0]):
        if not valid[i] or skip[i]:
            continue
        c = int(math.floor((hx[i] - x0) / res))
        r = int(math.floor((hy[i] - y0) / res))
        if 0 <= r < n and 0 <= c < n:
            grid[r, c] = 1


class LocalCostmap:
    """Obstacles seen by the lidar around the robot, and the distance field the critics read."""

    def __init__(self, params: CostmapParams | None = None):
        self.p = params or CostmapParams()
        self.res = self.p.resolution_m
        self.n = int(round(self.p.size_m / self.res))
        self.marks = np.zeros((self.n, self.n), dtype=np.uint8)  # 1 = seen occupied
        self.origin = None  # (x0, y0) of cell (0, 0), a multiple of the resolution
        self.distance = np.full((self.n, self.n), np.float32(self.p.size_m), dtype=np.float32)
        self._static = None

    def _recenter(self, x: float, y: float) -> None:
        half = self.n * self.res / 2
        x0 = math.floor((x - half) / self.res) * self.res
        y0 = math.floor((y - half) / self.res) * self.res
        if self.origin is None:
            self.origin = (x0, y0)
            return
        dc = int(round((x0 - self.origin[0]) / self.res))
        dr = int(round((y0 - self.origin[1]) / self.res))
        if dc or dr:
            shifted = np.zeros_like(self.marks)
            src = self.marks[max(dr, 0):self.n + min(dr, 0), max(dc, 0):self.n + min(dc, 0)]
            shifted[max(-dr, 0):max(-dr, 0) + src.shape[0], max(-dc, 0):max(-dc, 0) + src.shape[1]] = src
            self.marks = shifted
            self.origin = (x0, y0)

    def update(self, scan: Scan, scan_pose, tracks: list[Track] = (),
               static_map: OccupancyGrid | None = None) -> None:
        """Fold one scan (robot frame, taken at ``scan_pose``) into the map; rebuild the field."""
        x, y, th = (float(v) for v in scan_pose)
        self._recenter(x, y)
        angles = scan.angle_min + scan.angle_increment * np.arange(len(scan.ranges)) + th
        r = scan.ranges.astype(np.float64)
        hit = np.isfinite(r)
        # A beam with no return clears its whole length up to raytrace_range_m (Nav2's
        # inf_is_valid); without that, a person who walked away stays in front of a robot
        # that looks into an open hall.
        reach = self.p.raytrace_range_m if self.p.inf_is_valid else 0.0
        r = np.where(hit, r, reach)
        valid = hit | (reach > 0)
        hx, hy = x + r * np.cos(angles), y + r * np.sin(angles)
        skip = ~hit
        if self.p.clear_moving_tracks and tracks:
            for t in tracks:
                if t.confirmed and math.hypot(t.vx, t.vy) >= self.p.moving_speed_mps:
                    skip |= np.hypot(hx - t.x, hy - t.y) <= t.radius + self.p.track_clear_margin_m
        _raytrace(self.marks, self.origin[0], self.origin[1], self.res, x, y, hx, hy, valid, skip)
        lethal = self.marks.astype(bool)
        if static_map is not None and self.p.use_static_map:
            lethal |= self._static_window(static_map)
        if lethal.any():
            self.distance = (distance_transform_edt(~lethal) * self.res).astype(np.float32)
        else:
            self.distance = np.full((self.n, self.n), np.float32(self.p.size_m), dtype=np.float32)

    def _static_window(self, static_map: OccupancyGrid) -> np.ndarray:
        """The static map's cells under the window: a slice when the grids line up (same
        resolution, origins a whole number of cells apart), else sampled at cell centres."""
        col0 = (self.origin[0] - static_map.origin_x) / self.res
        row0 = (self.origin[1] - static_map.origin_y) / self.res
        aligned = (math.isclose(static_map.resolution, self.res)
                   and abs(col0 - round(col0)) < 1e-6 and abs(row0 - round(row0)) < 1e-6)
        if aligned:
            out = np.zeros((self.n, self.n), dtype=bool)
            r0, c0 = int(round(row0)), int(round(col0))
            rows, cols = static_map.data.shape
            rs, cs = max(r0, 0), max(c0, 0)
            re, ce = min(r0 + self.n, rows), min(c0 + self.n, cols)
            if rs < re and cs < ce:
                out[rs - r0:re - r0, cs - c0:ce - c0] = static_map.data[rs:re, cs:ce] >= OCCUPIED
            return out
        xs = self.origin[0] + (np.arange(self.n) + 0.5) * self.res
        ys = self.origin[1] + (np.arange(self.n) + 0.5) * self.res
        gx, gy = np.meshgrid(xs, ys)
        return static_map.occupied_at(gx, gy)
