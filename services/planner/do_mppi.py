"""DO-MPPI and standard MPPI from one code path: the local planner the paper proposes, and the one
it is compared with.

``do_mppi``: every critic, the dynamic-obstacle critic fed by the tracks, and (by default) moving
people kept out of the costmap so the critic, not a frozen snapshot, handles them.
``mppi``: the same optimizer and critics without the dynamic critic; people are only what the
current scans put in the costmap, as in the paper's "standard MPPI".
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from dompi.planning import Command, Observation, Status

from .costmap import LocalCostmap
from .followers import FollowerMemory
from .mppi.critics.dynamic_obstacles import predictions
from .mppi.optimizer import Optimizer
from .mppi.scene import Scene
from .params import PlannerParams, load_params
from .lane import LaneShift
from .reference_path import PathWindow, astar, straight_line
from .replan import Replanner
from .resume import WalkMemory


class MPPIPlanner:
    """A :class:`dompi.planning.Planner`: Observation in, Command out, costmap and path inside."""

    def __init__(self, params: PlannerParams | None = None, dynamic: bool = True,
                 name: str | None = None, background_noise: bool = True):
        params = params or load_params()
        if not dynamic:  # standard MPPI: people stay in the costmap as the scans see them
            params = dataclasses.replace(
                params, costmap=dataclasses.replace(params.costmap, clear_moving_tracks=False))
        self.params = params
        self.dynamic = dynamic
        self.name = name or ("do_mppi" if dynamic else "mppi")
        self.background_noise = background_noise
        self.optimizer = Optimizer(params, dynamic)
        self.costmap = LocalCostmap(params.costmap)
        self.lane = None             # built for the footprint of the first observation (_fit)
        self.resume = WalkMemory(params.resume) if params.resume.enabled else None
        self.followers = FollowerMemory(params.followers) if params.followers.enabled else None
        self.replanner = None
        self._footprint = None
        self._scan_stamp = None
        self._path_source = None
        self._window: PathWindow | None = None
        self._followed = None        # (window, the lane's shift of its path ahead) last cycle
        self.last = None  # the last CycleResult, for LocalPlan messages
        self.last_cycle_ms = float("nan")

    def _fit(self, footprint) -> None:
        """The lane and the replanner for this body (the observation's footprint, the one
        the critics score with); made again only if it changes."""
        if footprint == self._footprint:
            return
        p = self.params
        self._footprint = footprint
        self.lane = LaneShift(p.lane, footprint.half_width) if p.lane.enabled else None
        clearance = footprint.inscribed_radius + p.obstacles.collision_margin_m
        self.replanner = Replanner(p.replan, clearance, p.path.spacing_m) if p.replan.enabled else None

    def reset(self, rng: np.random.Generator) -> None:
        self.optimizer.reset(rng, background_noise=self.background_noise)
        self.costmap = LocalCostmap(self.params.costmap)
        self._scan_stamp = None
        self._path_source = None
        self._window = None
        self._followed = None
        self.last = None
        if self.lane is not None:
            self.lane.reset()
        if self.resume is not None:
            self.resume.reset()
        if self.followers is not None:
            self.followers.reset()
        if self.replanner is not None:
            self.replanner.reset()

    def close(self) -> None:
        """End the noise worker thread (a planner copy left running would hold it forever)."""
        if self.optimizer.noise is not None:
            self.optimizer.noise.close()

    def warm_up(self, footprint) -> None:
        """Plan on made-up scenes that pass every critic's gate (a far goal, the path behind the
        robot, a crossing, an oncoming and a standing person, every sample blocked), so each compiled kernel
        is ready before the first real goal: a kernel first met in a live cycle costs 0.3-0.9 s
        of compilation there, with the robot moving."""
        from dompi.msgs import Goal, Scan, Track

        def person(i, x, y, vx, vy):
            return Track(id=i, x=x, y=y, vx=vx, vy=vy, covariance=np.eye(4) * 0.01, confirmed=True)

        now = time.time()
        open_scan = np.full(800, np.inf, np.float32)
        open_scan[390:410] = 2.0
        boxed = np.full(800, 0.45, np.float32)   # an obstacle all round: every sample collides
        far, near = Goal(x=10.0, y=0.0), Goal(x=0.8, y=0.0, theta=math.pi / 2)
        scenes = [  # (heading, goal, scan, tracks, cycles): path_align waits for the samples to reach
            (0.0, far, open_scan, [person(1, 4.0, 1.0, 0.0, -1.0)], 12),
            (0.0, far, open_scan, [person(1, 4.0, 0.2, -1.0, 0.0)], 3),
            (math.pi / 2, far, open_scan, [person(1, 1.2, 0.2, 0.0, 0.0)], 3),
            (0.0, far, open_scan, [person(i, 0.6, dy, 0.0, 0.0) for i, dy in enumerate((-0.4, 0.0, 0.4))], 3),
            (0.0, far, boxed, [], 3),
            (0.0, near, open_scan, [], 3),
        ]
        for heading, goal, ranges, tracks, cycles in scenes:
            self.reset(np.random.default_rng(0))
            for k in range(cycles):
                t = now + 0.1 * k
                pose = np.array([0.0, 0.0, heading])
                obs = Observation(t=t, pose=pose, velocity=np.array([0.5, 0.0]), goal=goal,
                                  path=np.zeros((0, 3)), footprint=footprint,
                                  scan=Scan(stamp=t, ranges=ranges), scan_pose=pose, tracks=tracks)
                self.plan(obs)
        self.reset(np.random.default_rng())

    @property
    def path(self) -> np.ndarray | None:
        """The reference path the planner follows now (N×3, odom), or None before a goal."""
        return self._window.path if self._window is not None else None

    def reference_path(self, obs: Observation, given: bool = True) -> np.ndarray:
        """The path given in the observation (unless not ``given``), else A* on the static map,
        else a straight line."""
        if given and len(obs.path):
            return obs.path
        if obs.static_map is not None:
            clearance = obs.footprint.inscribed_radius + self.params.obstacles.collision_margin_m
            path = astar(obs.static_map, obs.pose, (obs.goal.x, obs.goal.y), clearance,
                         spacing_m=self.params.path.spacing_m)
            if path is not None:
                return path
        return straight_line(obs.pose, (obs.goal.x, obs.goal.y), self.params.path.spacing_m)

    def plan(self, obs: Observation) -> Command:
        t0 = time.perf_counter()
        cmd = self._plan(obs)
        self.last_cycle_ms = (time.perf_counter() - t0) * 1e3
        return cmd

    def _plan(self, obs: Observation) -> Command:
        self._fit(obs.footprint)
        x, y, th = (float(v) for v in obs.pose)
        goal_distance = math.hypot(obs.goal.x - x, obs.goal.y - y)
        heading_ok = obs.goal.theta is None or abs(math.remainder(th - obs.goal.theta, math.tau)) \
            <= obs.goal.yaw_tolerance
        if goal_distance <= obs.goal.tolerance and heading_ok:
            return Command(0.0, 0.0, {"status": Status.GOAL_REACHED.value})
        # plan the reference path again only for a new goal or a new given path, never per cycle
        # a given path by its content: an id() is reused once the old array is collected
        key = (obs.goal.x, obs.goal.y,
               hash(np.ascontiguousarray(obs.path).tobytes()) if len(obs.path) else None)
        if self._window is None or self._path_source != key:
            self._window = PathWindow(self.reference_path(obs), self.params.path.window_points)
            self._path_source = key
        self.last_costmap_ms = 0.0
        if obs.scan is not None and obs.scan.stamp != self._scan_stamp:
            t_map = time.perf_counter()
            self.costmap.update(obs.scan, obs.scan_pose, obs.tracks, obs.static_map)
            self._scan_stamp = obs.scan.stamp
            # a path the planner made itself (a line, or A* on the map) is planned again round
            # structure the scan shows; a path the caller gave is the caller's to change
            if self.replanner is not None and (self.params.replan.given_paths or not len(obs.path)):
                self.replanner.progress(obs.t, goal_distance)
                # the lane may already take the robot round it (a person standing in a passage,
                # who is structure to the tracker without a map): the path it follows counts
                window_then, followed = self._followed or (None, None)
                if window_then is not self._window:
                    followed = None          # a path the lane shifted that is not followed now
                detour = self.replanner.check(obs.t, self._window.path, self._window.index,
                                              (x, y, th), self.costmap, obs.tracks, followed=followed)
                if detour is not None:
                    self._window = PathWindow(detour, self.params.path.window_points)
            self.last_costmap_ms = (time.perf_counter() - t_map) * 1e3
        o = self.params.optimizer
        walking_on = self.resume.update(obs.tracks, obs.t) if self.resume is not None else []
        tracks = [*obs.tracks, *walking_on]
        if self.followers is not None:
            # someone keeping pace behind the robot slows when it does: not run from
            pacing = self.followers.update(obs.tracks, (x, y, th), float(obs.velocity[0]), obs.t)
            tracks = [t for t in tracks if t.id not in pacing]
        if self.dynamic and tracks:
            lead = max(obs.t - (obs.scan.stamp if obs.scan is not None else obs.t), 0.0)
            centres, radii, grow, tau = predictions(tracks, (x, y), lead, o.steps, o.model_dt_s,
                                                    self.params.dynamic_obstacles)
        else:
            centres = np.zeros((0, o.steps, 2), np.float32)
            radii = np.zeros((0, o.steps), np.float32)
            grow, tau = np.zeros((0, 3)), np.zeros(o.steps)
        goal = np.array([obs.goal.x, obs.goal.y,
                         np.nan if obs.goal.theta is None else obs.goal.theta], dtype=np.float64)
        origin = self.costmap.origin or (x - 1e6, y - 1e6)
        window = self._window.window(x, y)
        if len(window) < 2 and goal_distance > self.params.goal.threshold_to_consider_m:
            # run off the end of the path (swerved past the goal round a person, or let someone
            # walking its way pass first): nothing ahead to follow and too far for the goal
            # critics, so plan from here again, as a global planner would. A given path ends at
            # the goal too: what is left of it is the way back. (Left alone, the robot backed
            # towards its goal at 5 cm/s: dev same_direction_slow run 0 timed out)
            self._window = PathWindow(self.reference_path(obs, given=False),
                                      self.params.path.window_points)
            window = self._window.window(x, y)
        v_cap = None
        if self.lane is not None and goal_distance > self.params.goal.threshold_to_consider_m:
            # the path beyond the look-ahead too: where people further along it walk
            ahead = self._window.ahead(int(self.lane.reach_m / self.params.path.spacing_m) + 1)
            shifted = self.lane.shift(ahead, (x, y, th), obs.tracks, self.costmap.distance,
                                      self.costmap.origin, self.costmap.res, walking_on=walking_on)
            self._followed = (self._window, shifted if self.lane.offset != 0.0 else None)
            window = shifted[:len(window)]
            v_cap = self.lane.pace
        else:
            self._followed = None    # the critics follow the path itself now
        result = self.optimizer.cycle(Scene(
            state=(x, y, th), velocity=obs.velocity, path=window, goal=goal,
            goal_distance=goal_distance, costmap_distance=self.costmap.distance,
            costmap_origin=origin, costmap_resolution=self.costmap.res, footprint=obs.footprint,
            obstacles=centres, obstacle_radii=radii, obstacle_growth=grow, obstacle_tau=tau,
            v_cap=v_cap))
        result.predictions = centres
        self.last = result
        # "blocked" says why the robot cannot go on; a stop for collision says more, and wins
        blocked = self.replanner.blocked if self.replanner is not None else None
        status = result.status if result.status == Status.ALL_SAMPLES_COLLIDE.value else blocked or result.status
        return Command(result.v, result.w, {"status": status})


class DoMPPI(MPPIPlanner):
    def __init__(self, params: PlannerParams | None = None, **kwargs):
        super().__init__(params, dynamic=True, **kwargs)


class StandardMPPI(MPPIPlanner):
    def __init__(self, params: PlannerParams | None = None, **kwargs):
        super().__init__(params, dynamic=False, **kwargs)
