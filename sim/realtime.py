"""The world on the wall clock, standing in for the devices: the robot body moves as the
simulated chassis' wheels drive it, the RPLIDAR emulator casts its rays into the same world, and
people walk. Frames: the world is the scenario's; everything published is in ``odom``, the frame
whose origin is the robot's start pose (where the base bridge's odometry starts)."""

from __future__ import annotations

import math
import threading

import numpy as np

from dompi.msgs import SimTruth
from dompi.planning import Footprint

from .devices.chassis import SimulatedChassis
from .lidar import LidarModel, LidarParams, cast_swept, noisy
from .pedestrians import Crowd
from .robot import DiffDriveRobot, RobotParams
from .scenario import Episode
from .service_params import SimServiceParams  # noqa: F401  (re-exported)
from .world import World


class ChassisBody(DiffDriveRobot):
    """The robot body, where the simulated chassis' wheels have put it (not a command's
    integral over the world's step): the world, the truth and the lidar agree with the
    odometry however late any thread runs."""

    def __init__(self, params: RobotParams, chassis: SimulatedChassis, x: float, y: float, theta: float):
        super().__init__(params, x, y, theta)
        self.chassis = chassis
        # the chassis' frame (its start) in the world: the body starts at (x, y, θ)
        cx, cy, cth = chassis.body_pose()
        self._th0 = theta - cth
        c, s = math.cos(self._th0), math.sin(self._th0)
        self._x0, self._y0 = x - (c * cx - s * cy), y - (s * cx + c * cy)

    def to_world(self, poses: np.ndarray) -> np.ndarray:
        """N×3 chassis-frame poses (``SimulatedChassis.body_pose_at``) in the world."""
        c, s = math.cos(self._th0), math.sin(self._th0)
        return np.column_stack([self._x0 + c * poses[:, 0] - s * poses[:, 1],
                                self._y0 + s * poses[:, 0] + c * poses[:, 1], poses[:, 2] + self._th0])

    def step(self, v_cmd: float, w_cmd: float, dt: float, quick_stop: bool = False) -> None:
        """The wheels' motion, whatever the arguments: the chassis' firmware got the commands
        (and their quick-stop bit) over CAN."""
        x, y, th = self.to_world(np.array([self.chassis.body_pose()]))[0]
        self.x, self.y = float(x), float(y)
        self.theta = math.atan2(math.sin(th), math.cos(th))
        self.v, self.w = self.chassis.body_velocity()


class OdomFrame:
    """World ↔ odom: odom is the world seen from the robot's start pose."""

    def __init__(self, start: tuple[float, float, float]):
        self.x0, self.y0, self.th0 = start
        self.c, self.s = math.cos(self.th0), math.sin(self.th0)

    def point(self, x, y):
        dx, dy = np.asarray(x) - self.x0, np.asarray(y) - self.y0
        return self.c * dx + self.s * dy, -self.s * dx + self.c * dy

    def vector(self, vx, vy):
        return self.c * np.asarray(vx) + self.s * np.asarray(vy), -self.s * np.asarray(vx) + self.c * np.asarray(vy)

    def world_point(self, ox, oy):
        """An odom point in the world (the inverse of ``point``)."""
        ox, oy = np.asarray(ox), np.asarray(oy)
        return self.x0 + self.c * ox - self.s * oy, self.y0 + self.s * ox + self.c * oy

    def world_vector(self, vx, vy):
        """An odom vector in the world (the inverse of ``vector``)."""
        vx, vy = np.asarray(vx), np.asarray(vy)
        return self.c * vx - self.s * vy, self.s * vx + self.c * vy

    def pose(self, x, y, th):
        ox, oy = self.point(x, y)
        return float(ox), float(oy), math.atan2(math.sin(th - self.th0), math.cos(th - self.th0))

    def goal(self, goal: tuple[float, float, float | None]) -> tuple[float, float, float | None]:
        """A scenario goal (world x, y, optional heading) in odom."""
        x, y = self.point(goal[0], goal[1])
        th = None if goal[2] is None else math.atan2(math.sin(goal[2] - self.th0), math.cos(goal[2] - self.th0))
        return float(x), float(y), th


class WorldLidar:
    """The emulator's range source: rays at the asked angles from where the lidar was at each
    beam's own time (the chassis' pose trace), with the lidar model's noise and dropouts. A
    beam measured late (the emulator's thread ran late) still sees the world from where the
    robot was when the real head would have taken it."""

    def __init__(self, world: "RealTimeWorld", params: LidarParams, seed: int):
        self.world = world
        self.model = LidarModel(params)
        self.p = params
        self.rng = np.random.default_rng([seed, 1])
        static = world.world.static
        self.segments = static.segments.reshape(-1, 4)
        self.circles = static.circle_array

    def ranges(self, angles_rad: np.ndarray, t) -> np.ndarray:
        """``t``: the wall time of each beam (or one for all)."""
        _, peds = self.world.snapshot
        body = self.world.world.robot
        angles = np.asarray(angles_rad, float)
        poses = body.to_world(body.chassis.body_pose_at(np.broadcast_to(t, angles.shape)))
        p = self.model.p
        d, _ = cast_swept(poses, angles, self.segments, self.circles, lambda i: peds,
                          (p.mount_x_m, p.mount_y_m, p.mount_yaw_rad))
        r, dropout = noisy(d, self.rng, self.p)
        return np.where(dropout | ~np.isfinite(r), np.inf, r)


class RealTimeWorld:
    """Steps the scenario's world at a fixed rate on the caller's clock."""

    def __init__(self, episode: Episode, robot: RobotParams, chassis: SimulatedChassis, hold_until_goal: bool):
        self.episode = episode
        self.frame = OdomFrame(episode.start)
        body = ChassisBody(robot, chassis, *episode.start)
        self.footprint = Footprint(robot.length_m, robot.width_m)
        self.world = World(episode.static, body, Crowd(episode.pedestrians), self.footprint)
        self.ped_rng = np.random.default_rng([episode.seed, 3])
        self.held = hold_until_goal
        self.collisions = 0
        self.min_gap = math.inf
        self._lock = threading.Lock()
        self.snapshot = self._snap()

    def _snap(self):
        w = self.world
        peds = np.column_stack([w.crowd.pos, w.crowd.radius]).reshape(-1, 3) if len(w.crowd) else np.zeros((0, 3))
        return (w.robot.pose, np.ascontiguousarray(peds, float))

    def release(self) -> None:
        """The goal arrived: people start walking (scenario time starts now)."""
        self.held = False

    def step(self, dt: float) -> None:
        w = self.world
        was = w.collided
        if self.held:
            w.robot.step(0.0, 0.0, dt)                      # the body still moves; time stands
            w.ped_gaps = w.pedestrian_gaps()
        else:
            w.step(0.0, 0.0, dt, self.ped_rng)
        if w.ped_gaps.size:
            self.min_gap = min(self.min_gap, float(w.ped_gaps.min()))
        if w.collided and not was:
            self.collisions += 1
        self.snapshot = self._snap()

    def truth(self, stamp: float) -> SimTruth:
        w, f = self.world, self.frame
        x, y, th = f.pose(*w.robot.pose)
        if len(w.crowd):
            px, py = f.point(w.crowd.pos[:, 0], w.crowd.pos[:, 1])
            vx, vy = f.vector(w.crowd.vel[:, 0], w.crowd.vel[:, 1])
            peds = np.column_stack([px, py, vx, vy, w.crowd.radius]).astype(np.float64)
            ids = np.asarray(w.crowd.ids, np.int64)
        else:
            peds, ids = np.zeros((0, 5)), np.zeros(0, np.int64)
        return SimTruth(stamp=stamp, sim_time=w.t, x=x, y=y, theta=th, v=w.robot.v, w=w.robot.w,
                        pedestrians=peds, pedestrian_ids=ids, collision=w.collided)
