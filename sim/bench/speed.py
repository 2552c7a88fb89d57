"""``dompi bench sim``: what the simulator and the harness cost, apart from any planner.

1. One world step (robot, 5 pedestrians, exact collision checks) plus one 800-beam scan.
2. The harness's share of an episode whose planner takes 2.5 ms a step (the DO-MPPI budget):
   pure pursuit padded with a busy wait, so the machine is as loaded as with a real planner.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

from dompi.planning import Footprint
from services.planner.baselines.pure_pursuit import PurePursuit

from ..lidar import LidarModel
from ..pedestrians import Crowd, PedestrianSpec
from ..robot import DiffDriveRobot, RobotParams
from ..scenario import load as load_scenario
from ..world import World
from .episode import run_episode, stream
from .registry import TruthTracks


class BusyPlanner(PurePursuit):
    """Pure pursuit that takes ``budget_s`` of CPU a step, standing in for a real planner."""

    name = "busy_pure_pursuit"

    def __init__(self, budget_s: float):
        super().__init__()
        self.budget_s = budget_s

    def plan(self, obs):
        t_end = time.perf_counter() + self.budget_s
        cmd = super().plan(obs)
        while time.perf_counter() < t_end:
            pass
        return cmd


def time_world_step(n_pedestrians: int = 5, repeats: int = 2000) -> dict:
    episode = load_scenario("static").episode(0, stream(0, 0, "scenario"))
    rng = np.random.default_rng(0)
    peds = [PedestrianSpec(id=i + 1, waypoints=np.array([[3.0 + i, -3.0], [3.0 + i, 3.0]]),
                           speed_mps=1.0) for i in range(n_pedestrians)]
    world = World(episode.static, DiffDriveRobot(RobotParams()), Crowd(peds), Footprint())
    lidar = LidarModel()
    for _ in range(50):  # warm up the compiled kernels
        world.step(0.5, 0.0, 0.05, rng)
        lidar.scan(world, rng, world.t)
    samples = np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        world.step(0.5, 0.1, 0.05, rng)
        lidar.scan(world, rng, world.t)
        samples[i] = time.perf_counter() - t0
        if i % 200 == 199:  # keep the robot inside the hall
            world.robot.x, world.robot.y = 0.0, 0.0
    ms = samples * 1e3
    return {"pedestrians": n_pedestrians, "beams": lidar.p.beams,
            "static_segments": int(len(episode.static.segments)),
            "p50_ms": float(np.median(ms)), "p99_ms": float(np.percentile(ms, 99)),
            "mean_ms": float(ms.mean())}


def time_harness(planner_ms: float = 2.5, runs: int = 3) -> dict:
    sc = load_scenario("crossing_walk")
    fractions, walls, steps = [], [], []
    for run in range(runs):
        episode = sc.episode(0, stream(0, run, "scenario"))
        result = run_episode(episode, BusyPlanner(planner_ms / 1e3), TruthTracks(), run, 0)
        fractions.append(result.timing.harness_fraction)
        walls.append(result.timing.wall_s)
        steps.append(result.steps)
    return {"planner_ms": planner_ms, "episodes": runs, "steps": steps,
            "wall_s": walls, "harness_fraction_mean": float(np.mean(fractions)),
            "harness_fraction_max": float(np.max(fractions))}


def run(args) -> int:
    step = time_world_step()
    harness = time_harness()
    print(f"world step + scan ({step['pedestrians']} pedestrians, {step['beams']} beams, "
          f"{step['static_segments']} wall segments): p50 {step['p50_ms']:.3f} ms, "
          f"p99 {step['p99_ms']:.3f} ms")
    print(f"harness share of an episode with a {harness['planner_ms']} ms planner: "
          f"mean {100 * harness['harness_fraction_mean']:.1f} %, "
          f"max {100 * harness['harness_fraction_max']:.1f} % "
          f"(counterfactual branch included)")
    load = os.getloadavg()[0]
    print(f"machine: {os.cpu_count()} cores, load {load:.2f}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps({"world_step": step, "harness": harness,
                                               "machine": {"cpu_count": os.cpu_count(),
                                                           "load_avg_1min": load}}, indent=2))
        print(f"wrote {args.json}")
    return 0
