"""The reference path again, around what it did not know: A* on the local costmap.

Without a map the reference path is the straight line to the goal; with one it was planned on
the map. Either can run into structure only the scan shows (a box on the line, a door that is
shut). When the path within ``lookahead_m`` ahead comes closer to a lethal cell of the costmap
than the footprint's inscribed radius plus the margin, the part through the window is planned
again, on the costmap (Dijkstra over its cells, scipy's compiled graph search, with a premium
near obstacles so the path keeps to the middle), from the robot to the first point of the old
path that is clear ``target_past_m`` past the blockage (the scan sees only a box's near face, and
a rejoin just behind that face lies inside the box), and joined to the rest of the old path. At
most once per ``min_interval_s``. Where that point cannot be reached (the old path ran through a
wall into space the scan never saw, as a straight line does past an L-shaped corridor's inner
corner), the path goes instead the way the window shows towards the goal, and on in a straight
line. When there is no way round inside the window, or the robot has not come ``progress_m``
closer to the goal for ``stall_s``, the planner's status says ``blocked:`` and why.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from dompi.planning import Status

from .params import ReplanParams
from .reference_path import resample, straight_line
from .structure_memory import StructureMemory

_MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1))


def _search(distance: np.ndarray, start_rc, goal_rc, clearance_m: float, coarsen: int):
    """Dijkstra from the start over the grid's cells ``coarsen`` times larger that keep
    ``clearance_m`` from lethal cells (the start and goal, where given, may lie inside it), with
    a premium near obstacles: the path lengths (in coarse cells), predecessors and grid shape."""
    n0, m0 = distance.shape
    n, m = n0 // coarsen, m0 // coarsen
    d = distance[:n * coarsen, :m * coarsen].reshape(n, coarsen, m, coarsen).min(axis=(1, 3))
    s = (min(start_rc[0] // coarsen, n - 1), min(start_rc[1] // coarsen, m - 1))
    ok = d >= clearance_m
    ok[s] = True
    if goal_rc is not None:
        ok[min(goal_rc[0] // coarsen, n - 1), min(goal_rc[1] // coarsen, m - 1)] = True
    premium = np.clip(1.0 - d / 1.0, 0.0, 1.0)          # up to +100 % within 1 m of obstacles
    idx = np.arange(n * m).reshape(n, m)
    rows, cols, weights = [], [], []
    for dr, dc in _MOVES:
        r0, r1 = max(0, -dr), n - max(0, dr)
        c0, c1 = max(0, -dc), m - max(0, dc)
        a = idx[r0:r1, c0:c1]
        b = idx[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        both = ok[r0:r1, c0:c1] & ok[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        step = math.hypot(dr, dc) * (1.0 + premium[r0 + dr:r1 + dr, c0 + dc:c1 + dc])
        rows.append(a[both])
        cols.append(b[both])
        weights.append(step[both])
    graph = coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(n * m, n * m)).tocsr()
    dist, pred = dijkstra(graph, indices=idx[s], return_predecessors=True)
    return dist, pred, (n, m)


def _cells(pred: np.ndarray, m: int, k: int, coarsen: int) -> list[tuple[int, int]]:
    """The fine grid's cells (row, col) from the search's start to coarse cell ``k``."""
    out = []
    while k >= 0:
        out.append((int(k // m) * coarsen + coarsen // 2, int(k % m) * coarsen + coarsen // 2))
        k = pred[k]
    return out[::-1]


def grid_path(distance: np.ndarray, start_rc, goal_rc, clearance_m: float,
              coarsen: int = 2) -> list[tuple[int, int]] | None:
    """Cells (row, col, in ``distance``'s grid) from start to goal keeping ``clearance_m`` from
    lethal cells (``distance`` is metres to the nearest), or None. Searched on cells ``coarsen``
    times larger; the start and goal may lie inside the clearance (a robot beside a wall)."""
    dist, pred, (n, m) = _search(distance, start_rc, goal_rc, clearance_m, coarsen)
    g = min(goal_rc[0] // coarsen, n - 1) * m + min(goal_rc[1] // coarsen, m - 1)
    return _cells(pred, m, g, coarsen) if np.isfinite(dist[g]) else None


def grid_toward(distance: np.ndarray, start_rc, goal_rc, clearance_m: float,
                coarsen: int = 2) -> tuple[list[tuple[int, int]], bool]:
    """Cells from the start towards a goal (row, col of ``distance``'s grid, fractional; it
    may lie off the grid): to the goal where it is on the grid and can be reached, else to the
    reachable cell nearest the goal (at worst the start itself; of cells about as near, the one
    the shortest way off), keeping ``clearance_m`` as :func:`grid_path` does; and whether they
    end at the goal. Not the least path length plus the straight line on: past a wall that
    line is always shorter than any way round it, and every cell but those at the wall loses."""
    n0, m0 = distance.shape
    gr, gc = goal_rc
    on_grid = 0 <= gr < n0 and 0 <= gc < m0
    dist, pred, (n, m) = _search(distance, start_rc, (int(gr), int(gc)) if on_grid else None,
                                 clearance_m, coarsen)
    if on_grid:
        g = min(int(gr) // coarsen, n - 1) * m + min(int(gc) // coarsen, m - 1)
        if np.isfinite(dist[g]):
            return _cells(pred, m, g, coarsen), True
    centre = np.arange(n * m)
    rows, cols = centre // m * coarsen + coarsen / 2.0, centre % m * coarsen + coarsen / 2.0
    # nearest the goal (fine cells), a path length's hundredth to break ties
    total = np.hypot(rows - gr, cols - gc) + 0.01 * dist * coarsen
    return _cells(pred, m, int(np.argmin(total)), coarsen), False


class Replanner:
    def __init__(self, p: ReplanParams, clearance_m: float, spacing_m: float):
        self.p = p
        self.clearance_m = clearance_m
        self.spacing_m = spacing_m
        self.memory = StructureMemory(p.memory_s, p.person_margin_m, p.memory_min_marked_s)
        self.reset()

    def reset(self) -> None:
        # with the costmap (the planner's reset makes a new one): what the warm-up's made-up
        # scenes or a last episode marked must not stand in this one's way
        self.memory.reset()
        self._last_try = -math.inf
        self._best_distance = math.inf
        self._best_at = None
        self.blocked: str | None = None     # why the robot cannot go on, for the status

    def progress(self, t: float, goal_distance: float) -> None:
        """The robot's approach to the goal; stalled for ``stall_s`` is said in ``blocked``."""
        if self._best_at is None or goal_distance < self._best_distance - self.p.progress_m:
            self._best_distance, self._best_at = goal_distance, t
            if self.blocked and self.blocked.startswith(Status.BLOCKED.says("no progress")):
                self.blocked = None
        elif t - self._best_at > self.p.stall_s and not self.blocked:
            self.blocked = Status.BLOCKED.says(f"no progress for {t - self._best_at:.0f} s "
                                               f"({goal_distance:.1f} m from the goal)")

    def check(self, t: float, path: np.ndarray, start_index: int, pose, costmap,
              tracks=(), followed: np.ndarray | None = None) -> np.ndarray | None:
        """A new reference path when the one given is blocked ahead by structure, else None.
        People (the costmap's cells around a track) are the dynamic critic's and the lane's
        business, not a reason for a new path: they are taken out first. A track the tracker
        judged to be on structure (a box or a pillar it also follows) is not taken out: without
        a map the tracker follows such things too, and taking them out would put the path back
        through the box it went round."""
        if costmap.origin is not None:
            self.memory.add(t, costmap, tracks)     # every scan, whether or not it plans
        if costmap.origin is None or len(path) < 2 or t - self._last_try < self.p.min_interval_s:
            return None
        ahead = path[start_index:start_index + max(2, int(self.p.lookahead_m / self.spacing_m))]
        memory = self.memory.points()
        remembered = self._near(memory, ahead)
        # the costmap's own field has every lethal cell the structure has now, and more: clear
        # there and of what is remembered, clear of structure too, and its field is not needed
        hit = np.flatnonzero(self._distance(costmap, ahead[:, 0], ahead[:, 1]) < self.clearance_m)
        if len(hit) or len(remembered):
            costmap = _Structure(costmap, tracks, memory, self.p.person_margin_m)
            hit = np.flatnonzero(self._distance(costmap, ahead[:, 0], ahead[:, 1]) < self.clearance_m)
        if len(hit) and followed is not None and len(followed) >= 2:
            # the lane takes the robot to one side of the path (``followed``, from the robot on):
            # where that keeps clear of the structure, it already goes round it, and a detour
            # (the middle's way round, perhaps the other side) would only pull it back across
            n = max(2, int(self.p.lookahead_m / self.spacing_m))
            if not (self._distance(costmap, followed[:n, 0], followed[:n, 1]) < self.clearance_m).any():
                hit = hit[:0]
        if not len(hit):
            if self.blocked and self.blocked.startswith(Status.BLOCKED.says("the path")):
                self.blocked = None
            return None
        self._last_try = t
        first = start_index + int(hit[0])
        rest = path[first:]
        d_rest, inside = self._lookup(costmap, rest[:, 0], rest[:, 1])
        # past the blockage (its first run of too-close points), the first point that is clear
        free = np.flatnonzero(d_rest >= self.clearance_m)
        end = int(free[0]) if len(free) else len(rest)
        clear = np.flatnonzero(inside & (d_rest >= self.clearance_m + self.p.target_margin_m))
        # the scan shows only an obstacle's near face: a rejoin just behind it may lie inside it,
        # and a search to there goes round whichever side is still unseen, so rejoin further on
        # (or, the window ending first, at the last clear point in it)
        past = clear[clear >= end + int(round(self.p.target_past_m / self.spacing_m))]
        if not len(past):
            past = clear[clear >= end][-1:]
        if not len(past):
            where = rest[0]
            self.blocked = Status.BLOCKED.says(f"the path is shut at ({where[0]:.1f}, {where[1]:.1f}) "
                                               f"and no clear point past it in the local costmap")
            return None
        target = first + int(past[0])
        res = costmap.res
        cell = lambda x, y: (int((y - costmap.origin[1]) // res), int((x - costmap.origin[0]) // res))
        start = cell(pose[0], pose[1])
        cells = grid_path(costmap.distance, start, cell(path[target, 0], path[target, 1]),
                          self.clearance_m)
        if cells is None:
            return self._toward_goal(costmap, path, first, pose, start)
        self.blocked = None
        return np.vstack([self._detour(costmap, cells, pose, path[target, :2]),
                          path[target + 1:]]).astype(np.float32)

    def _detour(self, costmap, cells, pose, end) -> np.ndarray:
        """The searched cells as a path (N×3) from the robot to ``end``."""
        res = costmap.res
        pts = np.array([[costmap.origin[0] + (c + 0.5) * res, costmap.origin[1] + (r + 0.5) * res]
                        for r, c in cells])
        pts[0] = pose[:2]
        pts[-1] = end
        return resample(pts[::2] if len(pts) > 4 else pts, self.spacing_m)

    def _toward_goal(self, costmap, path, first: int, pose, start) -> np.ndarray | None:
        """No way to a point past the blockage on the old path: that path may run through a
        wall into space the scan never saw, the far side of an L-shaped corridor's inner
        corner, so that every point past it is beyond the wall. Then the way in the window
        towards the goal (the path's end): to it where it is in the window and can be reached,
        else as far as the costmap shows and on in a straight line. Taken where it ends
        ``progress_m`` nearer the goal than the blockage; else the path is blocked."""
        res, origin = costmap.res, costmap.origin
        goal = path[-1, :2].astype(np.float64)
        cells, at_goal = grid_toward(costmap.distance, start,
                                     ((goal[1] - origin[1]) / res, (goal[0] - origin[0]) / res),
                                     self.clearance_m)
        r, c = cells[-1]
        end = goal if at_goal else np.array([origin[0] + (c + 0.5) * res, origin[1] + (r + 0.5) * res])
        if len(cells) < 2 or np.hypot(*(end - goal)) > np.hypot(*(path[first, :2] - goal)) - self.p.progress_m:
            where = path[first]
            self.blocked = Status.BLOCKED.says(f"no way round the obstacle at ({where[0]:.1f}, "
                                               f"{where[1]:.1f}) in the local costmap")
            return None
        self.blocked = None
        detour = self._detour(costmap, cells, pose, end)
        if at_goal:
            return detour.astype(np.float32)
        return np.vstack([detour, straight_line(end, goal, self.spacing_m)[1:]]).astype(np.float32)

    @staticmethod
    def _lookup(costmap, x, y) -> tuple[np.ndarray, np.ndarray]:
        """(distance to structure, inside the costmap) at each point; inf outside. In the
        field's own precision: the lane judges its side on that field in float32, and a side it
        found just clear (a cell's centre exactly the clearance from a wall) read in float64
        was just too close here, so that a detour the other way round was searched."""
        c = np.floor((x - costmap.origin[0]) / costmap.res).astype(np.int64)
        r = np.floor((y - costmap.origin[1]) / costmap.res).astype(np.int64)
        n = costmap.distance.shape[0]
        inside = (r >= 0) & (c >= 0) & (r < n) & (c < n)
        out = np.full(len(x), np.inf, costmap.distance.dtype)
        out[inside] = costmap.distance[r[inside], c[inside]]
        return out, inside

    @classmethod
    def _distance(cls, costmap, x, y) -> np.ndarray:
        return cls._lookup(costmap, x, y)[0]

    def _near(self, points: np.ndarray, ahead: np.ndarray) -> np.ndarray:
        """The remembered points within the clearance of the path ahead."""
        if not len(points) or not len(ahead):
            return points[:0]
        lo, hi = ahead[:, :2].min(axis=0) - self.clearance_m, ahead[:, :2].max(axis=0) + self.clearance_m
        box = points[((points >= lo) & (points <= hi)).all(axis=1)]
        if not len(box):
            return box
        d = np.hypot(box[:, None, 0] - ahead[None, :, 0], box[:, None, 1] - ahead[None, :, 1])
        return box[d.min(axis=1) < self.clearance_m]


class _Structure:
    """The costmap's lethal cells and the remembered ones (odom points) inside its window, less
    those around tracked people, as a distance field."""

    def __init__(self, costmap, tracks, remembered: np.ndarray | None = None,
                 person_margin_m: float = 0.3):
        from scipy.ndimage import distance_transform_edt

        self.origin, self.res = costmap.origin, costmap.res
        lethal = costmap.marks.astype(bool)
        if remembered is not None and len(remembered):
            c = np.floor((remembered[:, 0] - self.origin[0]) / self.res).astype(np.int64)
            r = np.floor((remembered[:, 1] - self.origin[1]) / self.res).astype(np.int64)
            n = lethal.shape[0]
            inside = (r >= 0) & (c >= 0) & (r < n) & (c < n)
            lethal[r[inside], c[inside]] = True
        tracks = [t for t in tracks if not t.structure]
        if len(tracks) and lethal.any():
            n = lethal.shape[0]
            xs = self.origin[0] + (np.arange(n) + 0.5) * self.res
            ys = self.origin[1] + (np.arange(n) + 0.5) * self.res
            for tr in tracks:
                r = tr.radius + person_margin_m
                cs = slice(max(0, int((tr.x - r - self.origin[0]) / self.res)),
                           max(0, int((tr.x + r - self.origin[0]) / self.res) + 1))
                rs = slice(max(0, int((tr.y - r - self.origin[1]) / self.res)),
                           max(0, int((tr.y + r - self.origin[1]) / self.res) + 1))
                gx, gy = np.meshgrid(xs[cs], ys[rs])
                lethal[rs, cs] &= np.hypot(gx - tr.x, gy - tr.y) > r
        self.distance = (distance_transform_edt(~lethal) * self.res).astype(np.float32) if lethal.any() \
            else np.full(lethal.shape, np.float32(1e3), dtype=np.float32)
