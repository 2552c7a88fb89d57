"""What is not an obstacle to track: the static map's own cells, and walls.

With a static map, returns within ``map_margin_m`` of an occupied cell are the map and dropped
before segmentation's results are fitted. Without one (and with it), a segment that is longer than
a person can be (``max_extent_m``) or long and straight (a line fit's RMS residual under
``line_residual_m`` over ``line_min_length_m``) is a wall: no phantom tracks on walls. Longer than
anyone is across (``face_min_length_m``), the residual allowed grows with the range, as the
range noise does (1 % of it on an A2): a box's face 3.5 m away is as straight as its noise lets
it look, and was a "person" standing in the live stack.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import distance_transform_edt

from dompi.grid import OCCUPIED, OccupancyGrid

from .params import StaticRejectionParams
from .segmentation import Segment


class MapFilter:
    """Distance to the static map, computed once per map."""

    def __init__(self, grid: OccupancyGrid):
        self.grid = grid
        self.distance = distance_transform_edt(grid.data < OCCUPIED) * grid.resolution

    def off_map(self, points: np.ndarray, margin: float) -> np.ndarray:
        row, col = self.grid.world_to_cell(points[:, 0], points[:, 1])
        rows, cols = self.grid.data.shape
        inside = (row >= 0) & (row < rows) & (col >= 0) & (col < cols)
        d = np.full(len(points), np.inf)
        d[inside] = self.distance[row[inside], col[inside]]
        return d > margin


def is_wall(seg: Segment, p: StaticRejectionParams) -> bool:
    pts = seg.points
    extent = float(np.hypot(*(pts[-1] - pts[0])))
    if extent > p.max_extent_m:
        return True
    if extent < p.line_min_length_m or len(pts) < 3:
        return False
    centred = pts - pts.sum(axis=0) / len(pts)    # mean's arithmetic, without its overhead
    # the spread across the best line: the smaller eigenvalue of the 2×2 scatter
    sxx, syy = centred[:, 0] @ centred[:, 0], centred[:, 1] @ centred[:, 1]
    sxy = centred[:, 0] @ centred[:, 1]
    small = 0.5 * (sxx + syy) - np.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy)
    residual = np.sqrt(max(small, 0.0) / len(pts))
    if extent >= p.face_min_length_m:
        return residual < p.line_residual_m + p.face_residual_per_m * float(seg.ranges.sum() / len(seg.ranges))
    return residual < p.line_residual_m


def reject_static(segments: list[Segment], p: StaticRejectionParams,
                  map_filter: MapFilter | None) -> list[Segment]:
    out = []
    off = None
    if map_filter is not None and segments:
        # one lookup for every point of every segment
        allpts = np.vstack([s.points for s in segments])
        off = np.split(map_filter.off_map(allpts, p.map_margin_m),
                       np.cumsum([len(s.points) for s in segments])[:-1])
    for n, seg in enumerate(segments):
        if off is not None:
            keep = off[n]
            if keep.sum() < max(3, 0.5 * len(keep)):
                continue
            seg = Segment(seg.points[keep], seg.ranges[keep], seg.indices[keep],
                          seg.occluded_start, seg.occluded_end)
        if not is_wall(seg, p):
            out.append(seg)
    return out
