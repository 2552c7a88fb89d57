"""Where an encounter happens: a hall, a corridor or an aisle between shelves, on a straight or
L-shaped route, and the route's own coordinates (s along it, d to its left) that families place
people in.

The route starts at the origin heading +x. An L turns left (σ = +1) or right (σ = −1) at
``corner_s``; after it, s runs along ±y. Walls and shelves are oriented boxes of the static map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..world import Box, wall

WALL_M = 0.1          # wall thickness
END_M = 3.0           # the hall or corridor goes on this far beyond the start and the goal
PARALLEL_AISLE_M = 2.0


@dataclass
class Layout:
    kind: str                   # hall, corridor, aisle
    width_m: float              # between the walls (hall, corridor) or the shelves (aisle)
    length_m: float             # of the route
    turn: int = 0               # 0 straight, +1 an L to the left, −1 to the right
    corner_s: float = math.inf
    shelf_depth_m: float = 0.0
    shelf_length_m: tuple = (3.0, 4.0)
    cross_aisle_m: tuple = (1.4, 1.6)
    gaps: list = field(default_factory=list)      # (side, s_from, s_to): cross-aisles asked for
    boxes: list = field(default_factory=list)     # occluders the families add

    # --- the route's coordinates -------------------------------------------------------------
    def at(self, s: float, d: float = 0.0) -> np.ndarray:
        """The point s along the route, d to its left."""
        if self.turn == 0 or s <= self.corner_s:
            return np.array([s, d])
        a, sg = self.corner_s, self.turn
        return np.array([a - sg * d, sg * (s - a)])

    def heading(self, s: float) -> float:
        return 0.0 if self.turn == 0 or s <= self.corner_s else self.turn * math.pi / 2

    def along(self, s0: float, s1: float, d: float) -> np.ndarray:
        """Waypoints from s0 to s1 (either way) at offset d, through the corner when passed."""
        pts = [self.at(s0, d)]
        if self.turn and min(s0, s1) < self.corner_s < max(s0, s1):
            pts.append(np.array([self.corner_s - self.turn * d, d]))
        pts.append(self.at(s1, d))
        return np.array(pts)

    def route(self) -> list[list[float]]:
        """The intermediate points of the reference path (the corner)."""
        return [[self.corner_s, 0.0]] if self.turn else []

    @property
    def face_m(self) -> float:
        """Route to the inner face of the walls or shelves."""
        return self.width_m / 2 - (WALL_M / 2 if self.kind != "aisle" else 0.0)

    @property
    def lateral_max_m(self) -> float:
        """How far from the route a person may stand: to the hall's walls, through an aisle's
        cross-aisles into the next aisle, inside a corridor."""
        if self.kind == "aisle":
            return self.width_m / 2 + self.shelf_depth_m + PARALLEL_AISLE_M - 0.5
        return self.face_m - 0.5 if self.kind == "hall" else self.face_m - 0.3

    # --- the static world --------------------------------------------------------------------
    def static(self, rng: np.random.Generator) -> tuple[list[Box], list[float]]:
        """Walls, shelves and occluders, and the world bounds."""
        if self.turn:
            boxes = self._l_walls()
        else:
            half = self.width_m / 2
            if self.kind == "aisle":
                half += self.shelf_depth_m + PARALLEL_AISLE_M
            boxes = [wall(-END_M, -half, self.length_m + END_M, -half, WALL_M),
                     wall(-END_M, half, self.length_m + END_M, half, WALL_M),
                     wall(-END_M, -half, -END_M, half, WALL_M),
                     wall(self.length_m + END_M, -half, self.length_m + END_M, half, WALL_M)]
            if self.kind == "aisle":
                boxes += self._shelves(rng)
        boxes += self.boxes
        pts = np.vstack([b.corners() for b in boxes])
        lo, hi = pts.min(0) - 0.5, pts.max(0) + 0.5
        return boxes, [float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])]

    def _l_walls(self) -> list[Box]:
        a, b, h, sg = self.corner_s, self.length_m - self.corner_s, self.width_m / 2, self.turn
        if self.kind == "hall":   # one room that holds both legs
            x0, x1, y0, y1 = -END_M, a + h, -h, b + END_M
            corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
            walls = [(corners[i], corners[(i + 1) % 4]) for i in range(4)]
        else:                     # a corridor that turns
            walls = [((-END_M, -h), (a + h, -h)), ((a + h, -h), (a + h, b + END_M)),
                     ((-END_M, h), (a - h, h)), ((a - h, h), (a - h, b + END_M)),
                     ((-END_M, -h), (-END_M, h)), ((a - h, b + END_M), (a + h, b + END_M))]
        return [wall(p[0], sg * p[1], q[0], sg * q[1], WALL_M) for p, q in walls]

    def _shelves(self, rng) -> list[Box]:
        """Both rows of shelves from the start's end to the goal's, cut by cross-aisles: the
        ones asked for (an emergence's, a crossing's) and random ones between."""
        out = []
        for side in (1, -1):
            asked = sorted((a, b) for sd, a, b in self.gaps if sd in (side, 0))
            s, end = -END_M + 0.5, self.length_m + END_M - 0.5
            while s < end:
                nxt = next(((a, b) for a, b in asked if b > s), None)
                run = float(rng.uniform(*self.shelf_length_m))
                stop = min(s + run, end)
                if nxt is not None and stop > nxt[0]:
                    stop, after = nxt[0], nxt[1]
                else:
                    after = stop + float(rng.uniform(*self.cross_aisle_m))
                if stop - s > 0.3:
                    cy = side * (self.width_m / 2 + self.shelf_depth_m / 2)
                    out.append(Box((s + stop) / 2, cy, stop - s, self.shelf_depth_m))
                s = after
        return out


def draw_layout(kind: str, spec: dict, rng: np.random.Generator, straight: bool) -> Layout:
    """A layout of ``kind`` with its sizes drawn from ``spec`` (families.yaml ``layouts``)."""
    width = float(rng.uniform(*spec["width_m"]))
    length = float(rng.uniform(*spec["length_m"]))
    l_shape = rng.uniform() < spec.get("l_shape", 0.0)   # drawn always: a fixed stream use
    side = 1 if rng.uniform() < 0.5 else -1
    split = float(rng.uniform(0.45, 0.65))
    lay = Layout(kind, width, length)
    if kind == "aisle":
        lay.shelf_depth_m = float(rng.uniform(*spec["shelf_depth_m"]))
        lay.shelf_length_m = tuple(spec["shelf_length_m"])
        lay.cross_aisle_m = tuple(spec["cross_aisle_m"])
    if l_shape and not straight:
        lay.turn, lay.corner_s = side, split * length
    return lay
