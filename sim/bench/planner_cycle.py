"""``dompi bench planner``: how long one DO-MPPI cycle takes, and where the time goes.

A fixed, realistic scene: the robot at 0.6 m/s on a 100-point path, an 8 × 8 m costmap
(160 × 160 cells) holding a wall and a few boxes, and M people crossing nearby. Each cycle is
timed from noise to smoothed command (the optimizer's ``cycle``); the breakdown gives each stage
and each critic. Noise for the next cycle is drawn on a background thread, as in the planner.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

from dompi.msgs import Track
from dompi.planning import Footprint

from services.planner.costmap import LocalCostmap
from services.planner.do_mppi import load_params
from services.planner.mppi.critics.dynamic_obstacles import predictions
from services.planner.mppi.optimizer import Optimizer
from services.planner.mppi.scene import Scene
from services.planner.reference_path import straight_line


def scene(obstacles: int, params):
    rng = np.random.default_rng(5)
    costmap = LocalCostmap(params.costmap)
    costmap.origin = (-4.0, -4.0)
    lethal = np.zeros((costmap.n, costmap.n), dtype=bool)
    lethal[150:152, :] = True             # a wall 3.5 m to the left
    lethal[30:40, 100:110] = True         # boxes
    lethal[60:66, 130:140] = True
    from scipy.ndimage import distance_transform_edt

    costmap.distance = (distance_transform_edt(~lethal) * costmap.res).astype(np.float32)
    path = straight_line((0.0, 0.0), (5.0, 0.0), 0.05)[:100].astype(np.float32)
    tracks = [Track(id=i, x=float(rng.uniform(1.0, 4.0)), y=float(rng.uniform(-2.5, 2.5)),
                    vx=float(rng.uniform(-1.0, 1.0)), vy=float(rng.uniform(-1.2, 1.2)),
                    radius=0.3, covariance=np.eye(4) * 0.01, confirmed=True)
              for i in range(obstacles)]
    return costmap, path, tracks


def run_bench(samples: int, steps: int, obstacles: int, cycles: int, warmup: int = 20,
              variant: str | None = None) -> dict:
    """Time the cycle at K = samples, T = steps with the planner section's critics; or, with
    ``variant``, exactly as that variant runs (its K and T, its lane and pace, escapes)."""
    import dataclasses

    from dompi.config import load

    from services.planner.lane import LaneShift
    from services.planner.variants import apply

    if variant:
        params = apply(load().raw.get("planner") or {}, variant)
        samples, steps = params.optimizer.samples, params.optimizer.steps
    else:
        params = load_params()
        params = dataclasses.replace(params, optimizer=dataclasses.replace(
            params.optimizer, samples=samples, steps=steps))
    opt = Optimizer(params, dynamic=True)
    opt.reset(np.random.default_rng(0))
    costmap, path, tracks = scene(obstacles, params)
    fp = Footprint()
    o = params.optimizer
    lane = LaneShift(params.lane, fp.half_width) if params.lane.enabled else None
    full = straight_line((0.0, 0.0), (8.0, 0.0), 0.05).astype(np.float32)
    state, velocity = np.array([0.0, 0.0, 0.0]), np.array([0.6, 0.0])
    goal = np.array([10.0, 0.0, np.nan])
    cycle_ms, stages, critics = [], {}, {}
    for i in range(warmup + cycles):
        t0 = time.perf_counter()
        centres, radii, grow, tau = predictions(tracks, state[:2], 0.02, o.steps, o.model_dt_s,
                                                params.dynamic_obstacles)
        t_pred = time.perf_counter()
        window, v_cap = path, None
        if lane is not None:
            ahead = full[:int(params.lane.lookahead_m / params.path.spacing_m) + 1]
            window = lane.shift(ahead, state, tracks, costmap.distance, costmap.origin,
                                costmap.res)[:len(path)]
            v_cap = lane.pace
        t_lane = time.perf_counter()
        r = opt.cycle(Scene(state=state, velocity=velocity, path=window, goal=goal,
                            goal_distance=10.0, costmap_distance=costmap.distance,
                            costmap_origin=costmap.origin, costmap_resolution=costmap.res,
                            footprint=fp, obstacles=centres, obstacle_radii=radii,
                            obstacle_growth=grow, obstacle_tau=tau, v_cap=v_cap))
        t1 = time.perf_counter()
        if i < warmup:
            continue
        cycle_ms.append((t1 - t0) * 1e3)
        stages.setdefault("predict", []).append((t_pred - t0) * 1e3)
        if lane is not None:
            stages.setdefault("lane", []).append((t_lane - t_pred) * 1e3)
        for k, v in r.timing_ms.items():
            stages.setdefault(k, []).append(v)
        for k, v in r.critic_ms.items():
            critics.setdefault(k, []).append(v)
        time.sleep(0.005)  # a real planner runs at 20 Hz: the noise thread works in the gap
    a = np.array(cycle_ms)
    return {
        "variant": variant, "samples": samples, "steps": steps, "obstacles": obstacles,
        "path_points": len(path),
        "costmap_cells": list(costmap.distance.shape), "cycles": cycles,
        "p50_ms": float(np.percentile(a, 50)), "p90_ms": float(np.percentile(a, 90)),
        "p99_ms": float(np.percentile(a, 99)), "mean_ms": float(a.mean()),
        "stages_p50_ms": {k: float(np.median(v)) for k, v in stages.items()},
        "critics_p50_ms": {k: float(np.median(v)) for k, v in critics.items()},
        "machine": {"cpu_count": os.cpu_count(), "load_avg_1min": os.getloadavg()[0],
                    "numba_threads": _numba_threads()},
    }


def _numba_threads() -> int:
    import numba

    return int(numba.get_num_threads())


def run(args) -> int:
    r = run_bench(args.samples, args.steps, args.obstacles, args.cycles, variant=args.variant)
    print(f"DO-MPPI cycle{' (' + r['variant'] + ')' if r['variant'] else ''}, K={r['samples']} T={r['steps']} obstacles={r['obstacles']} "
          f"path={r['path_points']} costmap={r['costmap_cells'][0]}×{r['costmap_cells'][1]}: "
          f"p50 {r['p50_ms']:.3f} ms, p90 {r['p90_ms']:.3f} ms, p99 {r['p99_ms']:.3f} ms")
    print("| stage | p50 ms |\n|---|---|")
    for k, v in r["stages_p50_ms"].items():
        print(f"| {k} | {v:.3f} |")
    print("| critic | p50 ms |\n|---|---|")
    for k, v in r["critics_p50_ms"].items():
        print(f"| {k} | {v:.3f} |")
    m = r["machine"]
    print(f"machine: {m['cpu_count']} cores, load {m['load_avg_1min']:.2f}, "
          f"numba threads {m['numba_threads']}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(r, indent=2))
        print(f"wrote {args.json}")
    return 0
