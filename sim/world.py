"""The simulated world: static obstacles, the robot body, the pedestrians, exact collisions.

Static obstacles are oriented boxes (walls are thin boxes) and circles; they are rasterised on
demand into an occupancy grid for whoever needs a static map, and cut into line segments and
circles for the lidar's ray casting.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from dompi.geometry import rect_circle_distance, rect_corners, rect_point_signed_distance, rect_rects_distance
from dompi.grid import OCCUPIED, OccupancyGrid
from dompi.planning import Footprint

from .pedestrians import Crowd
from .robot import DiffDriveRobot


ACTIVE_CONTACT_MPS = 0.1   # faster than this towards a person at contact: the robot drove into them


@dataclass(frozen=True)
class Box:
    cx: float
    cy: float
    length: float  # along the box's own x
    width: float
    yaw: float = 0.0

    def corners(self) -> np.ndarray:
        return rect_corners(self.cx, self.cy, self.yaw, self.length / 2, self.width / 2)


@dataclass(frozen=True)
class Circle:
    cx: float
    cy: float
    radius: float


def wall(x0: float, y0: float, x1: float, y1: float, thickness: float = 0.1) -> Box:
    """A wall from (x0, y0) to (x1, y1) as a thin box."""
    length = float(np.hypot(x1 - x0, y1 - y0))
    return Box((x0 + x1) / 2, (y0 + y1) / 2, length, thickness, float(np.arctan2(y1 - y0, x1 - x0)))


class StaticWorld:
    """Boxes and circles that never move, inside ``bounds`` (xmin, ymin, xmax, ymax)."""

    def __init__(self, boxes: list[Box], circles: list[Circle], bounds: tuple[float, float, float, float]):
        self.boxes = list(boxes)
        self.circles = list(circles)
        self.bounds = bounds
        corners = [b.corners() for b in self.boxes]
        self.box_array = np.array([[b.cx, b.cy, b.yaw, b.length / 2, b.width / 2]
                                   for b in self.boxes]).reshape(-1, 5)
        self.segments = (np.array([[c[i], c[(i + 1) % 4]] for c in corners for i in range(4)])
                         .reshape(-1, 2, 2))
        self.circle_array = np.array([[c.cx, c.cy, c.radius] for c in self.circles]).reshape(-1, 3)
        self.box_edges = [np.array([[c[i], c[(i + 1) % 4]] for i in range(4)]) for c in corners]

    @functools.lru_cache(maxsize=4)
    def occupancy_grid(self, resolution: float = 0.05) -> OccupancyGrid:
        """Cells whose centre lies within half a cell diagonal of an obstacle are occupied, so the
        grid covers every obstacle completely."""
        xmin, ymin, xmax, ymax = self.bounds
        cols = int(np.ceil((xmax - xmin) / resolution))
        rows = int(np.ceil((ymax - ymin) / resolution))
        grid = OccupancyGrid(xmin, ymin, resolution, np.zeros((rows, cols), dtype=np.uint8))
        xs, ys = grid.cell_centers()
        gx, gy = np.meshgrid(xs, ys)
        margin = resolution * np.sqrt(0.5)
        occ = np.zeros((rows, cols), dtype=bool)
        for b in self.boxes:
            occ |= rect_point_signed_distance(gx, gy, b.cx, b.cy, b.yaw, b.length / 2, b.width / 2) <= margin
        for c in self.circles:
            occ |= np.hypot(gx - c.cx, gy - c.cy) - c.radius <= margin
        grid.data[occ] = OCCUPIED
        return grid

    def clearance(self, x: float, y: float, theta: float, fp: Footprint) -> float:
        """Distance from the robot body to the nearest static obstacle (0 when touching)."""
        best = np.inf
        if self.boxes:
            body = np.array([x, y, theta, fp.half_length, fp.half_width])
            best = float(rect_rects_distance(body, self.box_array).min())
        if len(self.circle_array):
            d = rect_circle_distance(x, y, theta, fp.half_length, fp.half_width,
                                     self.circle_array[:, 0], self.circle_array[:, 1],
                                     self.circle_array[:, 2])
            best = min(best, max(float(d.min()), 0.0))
        return float(best)


class World:
    """Everything that moves, stepped at a fixed dt; collision is exact and sticky."""

    def __init__(self, static: StaticWorld, robot: DiffDriveRobot, crowd: Crowd, footprint: Footprint):
        self.static = static
        self.robot = robot
        self.crowd = crowd
        self.footprint = footprint
        self.t = 0.0
        self.collided = False
        self.collided_with = ""
        self.contact_speed = None   # m/s the robot's body moved towards the person at contact
        self.ped_gaps = self.pedestrian_gaps()
        self.static_clearance = self.static.clearance(*robot.pose, footprint)

    def pedestrian_gaps(self) -> np.ndarray:
        """Signed gap from the robot body to each pedestrian's edge (< 0 overlapping)."""
        if not len(self.crowd):
            return np.zeros(0)
        fp, r = self.footprint, self.robot
        return rect_circle_distance(r.x, r.y, r.theta, fp.half_length, fp.half_width,
                                    self.crowd.pos[:, 0], self.crowd.pos[:, 1], self.crowd.radius)

    def contact_kind(self) -> str:
        """Whose fault the first contact was: ``active`` when the robot moved towards the person
        faster than ACTIVE_CONTACT_MPS, ``passive`` when it stood or moved away and was walked
        into, ``static`` for a static obstacle."""
        if self.contact_speed is None:
            return "static"
        return "active" if self.contact_speed > ACTIVE_CONTACT_MPS else "passive"

    def closing_speed(self, i: int) -> float:
        """How fast the robot's body moves towards pedestrian ``i`` at its nearest point: the
        velocity of the footprint point closest to them (translation and turn) along the
        direction to their centre. > 0: the robot drives at them; <= 0: it stands or backs away."""
        r, fp = self.robot, self.footprint
        c, s = np.cos(r.theta), np.sin(r.theta)
        dx, dy = self.crowd.pos[i, 0] - r.x, self.crowd.pos[i, 1] - r.y
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        qx = min(max(lx, -fp.half_length), fp.half_length)
        qy = min(max(ly, -fp.half_width), fp.half_width)
        nx, ny = lx - qx, ly - qy
        norm = np.hypot(nx, ny)
        if norm < 1e-9:                    # the centre is inside the body: towards it from the middle
            nx, ny, norm = lx, ly, max(np.hypot(lx, ly), 1e-9)
        vx, vy = r.v - r.w * qy, r.w * qx  # body-frame velocity of the point (qx, qy)
        return float((vx * nx + vy * ny) / norm)

    def step(self, v_cmd: float, w_cmd: float, dt: float, ped_rng: np.random.Generator,
             quick_stop: bool = False, place=None) -> None:
        """One step: the robot driven by the command, or put at ``place`` (x, y, θ, v, w: a
        recorded run's state, ``dompi bench replay``); the people walk; contact is checked."""
        r, fp = self.robot, self.footprint
        body = (r.x, r.y, r.theta, r.v, fp.half_length, fp.half_width)  # before it moves: both see t
        if place is None:
            self.robot.step(v_cmd, w_cmd, dt, quick_stop)
        else:
            r.x, r.y, r.theta, r.v, r.w = (float(a) for a in place)
        self.crowd.step(self.t, dt, ped_rng, body, self.static.box_edges)
        self.t += dt
        self._check_contact()

    def _check_contact(self) -> None:
        self.ped_gaps = self.pedestrian_gaps()
        self.static_clearance = self.static.clearance(*self.robot.pose, self.footprint)
        if not self.collided:
            if self.ped_gaps.size and self.ped_gaps.min() < 0:
                i = int(self.ped_gaps.argmin())
                self.collided, self.collided_with = True, f"pedestrian {int(self.crowd.ids[i])}"
                self.contact_speed = self.closing_speed(i)
            elif self.static_clearance <= 0.0:
                self.collided, self.collided_with = True, "static obstacle"
