"""The reference path: A* on the inflated static map, a straight line without one, and the window
of it that the critics see.

A* runs 8-connected on the static map coarsened to ``search_resolution_m`` and inflated by the
footprint's inscribed radius plus a margin, then the path is shortened by line of sight
(Theta*-like string pulling) and resampled every ``spacing_m``. It is planned again when the part
ahead of the robot runs through a lethal cell of the map it was planned on plus the costmap.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from scipy.ndimage import binary_dilation, distance_transform_edt

from dompi.grid import OCCUPIED, OccupancyGrid


def resample(points: np.ndarray, spacing_m: float) -> np.ndarray:
    """A polyline (N×2) as N'×3 poses every ``spacing_m``, headings along the segments."""
    pts = [points[0]]
    for a, b in zip(points[:-1], points[1:]):
        n = max(1, int(math.ceil(float(np.hypot(*(b - a))) / spacing_m)))
        pts.extend(a + (b - a) * (k / n) for k in range(1, n + 1))
    xy = np.array(pts, dtype=np.float64)
    d = np.diff(xy, axis=0)
    heading = np.arctan2(d[:, 1], d[:, 0]) if len(d) else np.zeros(0)
    heading = np.append(heading, heading[-1] if len(heading) else 0.0)
    return np.column_stack([xy, heading])


def straight_line(start, goal, spacing_m: float = 0.05) -> np.ndarray:
    return resample(np.array([start[:2], goal[:2]], dtype=np.float64), spacing_m)


def _coarsen(grid: OccupancyGrid, factor: int) -> np.ndarray:
    occ = grid.data >= OCCUPIED
    rows, cols = occ.shape
    r, c = rows // factor * factor, cols // factor * factor
    out = occ[:r, :c].reshape(r // factor, factor, c // factor, factor).any(axis=(1, 3))
    return out


def _line_free(blocked: np.ndarray, a, b) -> bool:
    n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) * 2 + 1
    rr = np.round(np.linspace(a[0], b[0], n)).astype(int)
    cc = np.round(np.linspace(a[1], b[1], n)).astype(int)
    return not blocked[rr, cc].any()


def astar(grid: OccupancyGrid, start, goal, clearance_m: float, search_resolution_m: float = 0.1,
          spacing_m: float = 0.05) -> np.ndarray | None:
    """The shortest path keeping ``clearance_m`` from obstacles, or None when there is none.

    Start and goal cells inside the inflation are allowed (the robot may start near a wall), the
    rest of the path keeps the clearance; costs add a small premium near obstacles so the path
    keeps to the middle of passages.
    """
    factor = max(1, int(round(search_resolution_m / grid.resolution)))
    res = grid.resolution * factor
    occ = _coarsen(grid, factor)
    radius_cells = int(math.ceil(clearance_m / res))
    yy, xx = np.mgrid[-radius_cells:radius_cells + 1, -radius_cells:radius_cells + 1]
    blocked = binary_dilation(occ, structure=(xx**2 + yy**2) <= radius_cells**2)
    dist = distance_transform_edt(~occ) * res
    premium = np.clip(1.0 - dist / 1.5, 0.0, 1.0)  # up to +100 % cost within 1.5 m of obstacles
    rows, cols = blocked.shape

    def cell(p):
        return (int(np.clip((p[1] - grid.origin_y) // res, 0, rows - 1)),
                int(np.clip((p[0] - grid.origin_x) // res, 0, cols - 1)))

    s, g = cell(start), cell(goal)
    blocked[s] = blocked[g] = False
    moves = [(-1, 0, 1.0), (1, 0, 1.0), (0, -1, 1.0), (0, 1, 1.0),
             (-1, -1, math.sqrt(2)), (-1, 1, math.sqrt(2)), (1, -1, math.sqrt(2)), (1, 1, math.sqrt(2))]
    best = {s: 0.0}
    parent = {s: None}
    frontier = [(0.0, s)]
    while frontier:
        _, cur = heapq.heappop(frontier)
        if cur == g:
            break
        base = best[cur]
        for dr, dc, step in moves:
            nxt = (cur[0] + dr, cur[1] + dc)
            if not (0 <= nxt[0] < rows and 0 <= nxt[1] < cols) or blocked[nxt]:
                continue
            cost = base + step * (1.0 + premium[nxt])
            if cost < best.get(nxt, math.inf):
                best[nxt] = cost
                parent[nxt] = cur
                h = math.hypot(nxt[0] - g[0], nxt[1] - g[1])
                heapq.heappush(frontier, (cost + h, nxt))
    if g not in parent:
        return None
    cells = [g]
    while parent[cells[-1]] is not None:
        cells.append(parent[cells[-1]])
    cells.reverse()
    # Line-of-sight shortening: keep a vertex only where the straight line would be blocked.
    keep = [cells[0]]
    for i in range(1, len(cells) - 1):
        if not _line_free(blocked, keep[-1], cells[i + 1]):
            keep.append(cells[i])
    keep.append(cells[-1])
    pts = np.array([[grid.origin_x + (c + 0.5) * res, grid.origin_y + (r + 0.5) * res] for r, c in keep])
    pts[0], pts[-1] = start[:2], goal[:2]
    return resample(pts, spacing_m)


class PathWindow:
    """Follows the robot along a reference path and hands out the next ``points`` of it."""

    def __init__(self, path: np.ndarray, points: int):
        self.path = np.asarray(path, dtype=np.float32)
        self.points = points
        self.index = 0

    def window(self, x: float, y: float) -> np.ndarray:
        if len(self.path) == 0:
            return self.path
        lo = self.index
        hi = min(len(self.path), lo + max(4 * self.points, 200))
        d = np.hypot(self.path[lo:hi, 0] - x, self.path[lo:hi, 1] - y)
        self.index = lo + int(np.argmin(d))
        return self.path[self.index:self.index + self.points]

    def ahead(self, points: int) -> np.ndarray:
        """The next ``points`` from the last :meth:`window`'s start."""
        return self.path[self.index:self.index + points]
