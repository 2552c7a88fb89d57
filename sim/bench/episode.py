"""One lockstep episode: scan → tracks → planner → command → robot, at a fixed control step.

Every random source draws from its own stream of the episode seed (``stream``), so a run is
repeatable bit for bit and an episode without its pedestrians stays identical to the real one
until the first scan that sees a pedestrian. That is how the response time is measured: at that
scan the episode forks a counterfactual branch (same robot, planner and tracker state, same
lidar noise, no pedestrians) and steps both side by side until their commands differ.
"""

from __future__ import annotations

import copy
import math
import time

import numpy as np

from dompi.msgs import Goal
from dompi.planning import Command, Footprint, Observation

from ..config import SimConfig
from ..lidar import LidarModel
from ..pedestrians import Crowd
from ..robot import DiffDriveRobot
from ..scenario import SCENARIO_STREAM, Episode
from ..world import World
from . import metrics
from .result import EpisodeResult, Timing

STREAMS = {"scenario": SCENARIO_STREAM, "lidar": 1, "planner": 2, "pedestrians": 3, "tracker": 4}

# A command differs from the counterfactual's when either component differs by more than this.
RESPONSE_DV_MPS = 0.05
RESPONSE_DW_RPS = 0.1


def stream(seed: int, run: int, name: str) -> np.random.Generator:
    """The random stream ``name`` of episode ``run`` under the batch seed ``seed``."""
    return np.random.default_rng([seed, run, STREAMS[name]])


class _Run:
    """The state of one simulated robot: its world, planner, track source, safety layer (or
    None) and random streams."""

    def __init__(self, episode: Episode, world: World, planner, tracks, lidar: LidarModel,
                 lidar_rng, ped_rng, cfg: SimConfig, safety=None, known_map: bool = True):
        self.episode, self.world, self.planner, self.tracks = episode, world, planner, tracks
        self.safety = safety
        self.decision = None
        self.lidar, self.lidar_rng, self.ped_rng, self.cfg = lidar, lidar_rng, ped_rng, cfg
        self.scan = None
        self.scan_pose = None
        self.current_tracks = []
        self.planner_s: list[float] = []
        self.goal = Goal(x=episode.goal[0], y=episode.goal[1], theta=episode.goal[2],
                         tolerance=episode.goal_tolerance_m)
        self.known_map = known_map
        self.static_map = episode.static.occupancy_grid(0.05) if known_map else None
        # the route is the map's (a global planner on it): without a map, only the goal, and
        # the planner's own straight line round what the scan shows, as live
        self.route = episode.route if known_map else np.zeros((0, 3), dtype=np.float32)

    def take_scan(self) -> np.ndarray:
        self.scan, hits = self.lidar.scan(self.world, self.lidar_rng, stamp=self.world.t)
        self.scan_pose = np.array(self.world.robot.pose)
        if self.safety is not None:
            self.safety.on_scan(self.scan, self.scan_pose)
        return hits

    def update_tracks(self, hits: np.ndarray) -> None:
        self.current_tracks = self.tracks.update(self.scan, hits, self.world)
        if self.safety is not None:
            self.safety.on_tracks(self.current_tracks, self.world.t)

    def command(self) -> Command:
        r = self.world.robot
        obs = Observation(t=self.world.t, pose=np.array(r.pose), velocity=np.array([r.v, r.w]),
                          goal=self.goal, path=self.route, footprint=self.world.footprint,
                          scan=self.scan, scan_pose=self.scan_pose, tracks=self.current_tracks,
                          static_map=self.static_map)
        t0 = time.perf_counter()
        cmd = self.planner.plan(obs)
        self.planner_s.append(time.perf_counter() - t0)
        if not (math.isfinite(cmd.v) and math.isfinite(cmd.w)):
            raise ValueError(f"planner {self.planner.name} returned a non-finite command {cmd}")
        if self.safety is None:
            return cmd
        # the last hop before the wheels, as in the base bridge
        d = self.decision = self.safety.limit(cmd.v, cmd.w, self.world.t, r.pose, (r.v, r.w))
        return Command(d.v, d.w, {**cmd.info, "safety": d.action})

    def advance(self, cmd: Command, place=None) -> None:
        quick_stop = self.decision is not None and self.decision.quick_stop
        self.world.step(cmd.v, cmd.w, self.cfg.control_dt_s, self.ped_rng, quick_stop, place)

    def fork_without_pedestrians(self, lidar_state: dict) -> "_Run":
        """The counterfactual: this run's state as it was before the current scan, minus people."""
        r = self.world.robot
        robot = DiffDriveRobot(r.p, r.x, r.y, r.theta)
        robot.v, robot.w = r.v, r.w
        world = World(self.world.static, robot, Crowd([]), self.world.footprint)
        world.t = self.world.t
        lidar_rng = np.random.default_rng()
        lidar_rng.bit_generator.state = lidar_state
        branch = _Run(self.episode, world, copy.deepcopy(self.planner),
                      copy.deepcopy(self.tracks), self.lidar, lidar_rng, self.ped_rng, self.cfg,
                      copy.deepcopy(self.safety), self.known_map)
        branch.scan, branch.scan_pose = self.scan, self.scan_pose
        branch.current_tracks = list(self.current_tracks)
        return branch


def _close(run: "_Run | None") -> None:
    """Let a counterfactual's planner release what it holds (a noise thread, say)."""
    if run is not None and hasattr(run.planner, "close"):
        run.planner.close()
    return None


def make_safety(params, cfg: SimConfig):
    """The base bridge's safety layer for the lockstep loop: its command period is the control step."""
    import dataclasses

    from dompi.config import load
    from dompi.safety import SafetyLayer

    return SafetyLayer(dataclasses.replace(params, command_period_s=cfg.control_dt_s),
                       Footprint.of(load().footprint))


def run_episode(episode: Episode, planner, tracks, run: int, seed: int,
                cfg: SimConfig | None = None, record: bool = True, observer=None,
                safety=None, known_map: bool = True, follow=None) -> EpisodeResult:
    """Run one episode to success, collision or timeout; returns its metrics (see metrics.py).
    ``record`` keeps the pedestrians' positions at every step, for plots; ``observer(world,
    scan, tracks, planner, cmd)``, if given, sees every step before the world advances;
    ``safety`` (``SafetyParams``, or None for none) puts the safety layer between the planner
    and the robot; ``known_map`` False gives the planner no map and no route, only the goal
    (live, the robot has none);
    ``follow(t)``, if given, is a recorded run's robot state (x, y, θ, v, w) at time t, or None
    from when the planner drives: until then the robot moves as recorded while the planner,
    tracker and safety layer see everything and decide, unheeded (``dompi bench replay``)."""
    cfg = cfg or SimConfig()
    wall0 = time.perf_counter()
    fp = Footprint(cfg.robot.length_m, cfg.robot.width_m)
    robot = DiffDriveRobot(cfg.robot, *episode.start)
    world = World(episode.static, robot, Crowd(episode.pedestrians), fp)
    lidar = LidarModel(cfg.lidar)
    planner.reset(stream(seed, run, "planner"))
    main = _Run(episode, world, planner, tracks, lidar, stream(seed, run, "lidar"),
                stream(seed, run, "pedestrians"), cfg,
                None if safety is None else make_safety(safety, cfg), known_map)

    dt = cfg.control_dt_s
    scan_every = max(1, round(lidar.period_s / dt))
    max_steps = int(math.ceil(episode.timeout_s / dt))
    rec = metrics.Recorder(episode, record_pedestrians=record)
    branch: _Run | None = None
    first_sight_s = None
    response_s = None
    counterfactual_planner_s = 0.0
    outcome = "timeout"

    for k in range(max_steps):
        if k % scan_every == 0:
            lidar_state = main.lidar_rng.bit_generator.state
            hits = main.take_scan()
            if first_sight_s is None and (hits >= 0).any():
                first_sight_s = world.t
                branch = main.fork_without_pedestrians(lidar_state)
                branch_hits = branch.take_scan()
                branch.update_tracks(branch_hits)
            elif branch is not None:
                branch.update_tracks(branch.take_scan())
            main.update_tracks(hits)
        cmd = main.command()
        if branch is not None:
            cf = branch.command()
            counterfactual_planner_s += branch.planner_s[-1]
            if abs(cmd.v - cf.v) > RESPONSE_DV_MPS or abs(cmd.w - cf.w) > RESPONSE_DW_RPS:
                response_s = world.t - first_sight_s
                branch = _close(branch)
            elif world.t - first_sight_s > cfg.counterfactual_horizon_s:
                branch = _close(branch)
            else:
                branch.advance(cf)
        rec.step(world, cmd, main.decision)
        if observer is not None:
            observer(world, main.scan, main.current_tracks, planner, cmd)
        main.advance(cmd, follow(world.t + dt) if follow is not None else None)
        rec.after_step(world)
        if world.collided:
            outcome = "collision"
            break
        if math.hypot(robot.x - episode.goal[0], robot.y - episode.goal[1]) <= episode.goal_tolerance_m:
            outcome = "success"
            break

    branch = _close(branch)
    result = rec.finish(outcome, world, first_sight_s, response_s)
    planner_s = np.array(main.planner_s)
    wall = time.perf_counter() - wall0
    result.timing = Timing(
        planner_ms_mean=float(planner_s.mean() * 1e3) if planner_s.size else 0.0,
        planner_ms_p99=float(np.percentile(planner_s, 99) * 1e3) if planner_s.size else 0.0,
        wall_s=wall,
        harness_fraction=float((wall - planner_s.sum() - counterfactual_planner_s) / wall) if wall > 0 else 0.0,
    )
    result.planner_step_ms = (planner_s * 1e3).astype(np.float32)
    return result
