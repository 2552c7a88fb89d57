"""``dompi bench tracker``: the tracker on simulated scans, scored against ground truth.

The robot drives the scenario's route with pure pursuit, standing still while anybody is within
0.5 m (people still walk into it; collisions do not stop the run: the tracker is under test), for
the scenario's timeout; the tracker gets each
800-beam scan with its noise and dropouts (taken at one instant, or with ``--scans live`` as the
live tracker gets it: live_scans.py), and the episode's static map (none with ``--map off``, as
live). A scenario is a file or an encounter family (``encounter:group``). Per scan, the confirmed
tracks are matched to the true pedestrians (Hungarian on distance, within 1 m).

Reported: position RMSE of matched tracks; velocity RMSE 0.5 s and 1.0 s after each person's
first sight (a person without a confirmed track then counts as a miss); ID switches (a person's
matched track id changing); false confirmed tracks per minute (confirmed ids never matched to a
person, and those within 0.5 m of a static obstacle, i.e. on walls); time to confirm (first sight
to the first matched confirmed track); ms per scan.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment

from dompi.errors import UserError
from dompi.msgs import Goal
from dompi.planning import Footprint, Observation
from services.planner.baselines.pure_pursuit import PurePursuit
from sim.bench.episode import stream
from sim.lidar import LidarModel
from sim.pedestrians import Crowd
from sim.config import load_config
from sim.robot import DiffDriveRobot
from sim.encounters import SPLITS, load as load_scenario
from sim.world import World
from sim.bench.live_scans import LiveScans
from sim.bench.replay import RUN_DIR_NAME, drawing, follower, load_trail, to_world

from services.tracker.tracker import Tracker

MATCH_M = 1.0
WALL_M = 0.5


def _warm_up() -> None:
    """Load or compile the tracker's kernels before anything is timed."""
    from services.tracker.circle_fit import fit_circle
    from services.tracker.params import CircleParams

    a = np.linspace(-1.0, 1.0, 12)
    arc = np.column_stack([3 - 0.3 * np.cos(a), 0.3 * np.sin(a)])
    fit_circle(arc, (0.0, 0.0), CircleParams())
    fit_circle(arc[:3], (0.0, 0.0), CircleParams())     # too short to fit: the prior's kernel


def run_episode(name: str, run: int, seed: int, scans: str = "instant", known_map: bool = True,
                follow_dir: Path | None = None) -> dict:
    """``scans``: "instant" (the lockstep bench's) or "live" (as the live tracker gets them:
    live_scans.py); ``known_map`` False: the tracker has no map, as live; ``follow_dir``: a live
    run directory whose robot trail (``truth.npz``) the robot follows in place of pure pursuit,
    to the trail's end (the people walk on after it as the drawing has them)."""
    _warm_up()
    cfg = load_config()                          # the lockstep bench's step, robot and lidar
    ep = load_scenario(name).draw(seed, run)
    follow = None
    if follow_dir is not None:
        trail = to_world(load_trail(follow_dir), ep.start)
        follow = follower(trail, float(trail[-1, 0]))
    fp = Footprint(cfg.robot.length_m, cfg.robot.width_m)
    world = World(ep.static, DiffDriveRobot(cfg.robot, *ep.start), Crowd(ep.pedestrians), fp)
    lidar = LidarModel(cfg.lidar)
    lidar_rng, ped_rng = stream(seed, run, "lidar"), stream(seed, run, "pedestrians")
    live = LiveScans(ep.static, cfg.lidar, lidar_rng) if scans == "live" else None
    tracker = Tracker(static_map=ep.static.occupancy_grid(0.05) if known_map else None)
    driver = PurePursuit()
    goal = Goal(x=ep.goal[0], y=ep.goal[1], tolerance=ep.goal_tolerance_m)
    dt = cfg.control_dt_s
    steps, scan_every = int(ep.timeout_s / dt), max(1, round(lidar.period_s / dt))
    first_sight: dict[int, float] = {}
    confirmed_at: dict[int, float] = {}
    matched_ids: dict[int, list[int]] = {}
    pos_err, vel_err_at = [], {0.5: [], 1.0: []}
    vel_sampled: dict[tuple, bool] = {}
    misses = {0.5: 0, 1.0: 0}
    ever_matched: set[int] = set()
    confirmed_ids: set[int] = set()
    on_walls: set[int] = set()
    ms = []
    published = []
    for k in range(steps):
        if live is not None:
            people = np.column_stack([world.crowd.pos, world.crowd.radius])
            live.record(world.t, world.robot.pose, people)
        if k % scan_every == 0:
            if live is None:
                scan, hits = lidar.scan(world, lidar_rng, world.t)
                t0 = time.perf_counter()
                tracks = tracker.update(scan, world.robot.pose, scan.stamp)
                seen = np.unique(hits[hits >= 0])
                ms.append((time.perf_counter() - t0) * 1e3)
            else:     # each revolution completed since, at its stamp, as the tracker service does
                seen = set()
                for scan, pose, beam_times, hit in live.take(world.t):
                    t0 = time.perf_counter()
                    published = tracker.update(scan, pose, scan.stamp, beam_times=beam_times)
                    ms.append((time.perf_counter() - t0) * 1e3)
                    seen.update(int(i) for i in hit)
                # scored where they predict the people now (the last scan closed before now)
                ahead = world.t - tracker.last_stamp if tracker.last_stamp is not None else 0.0
                tracks = [dataclasses.replace(t, x=t.x + t.vx * ahead, y=t.y + t.vy * ahead)
                          for t in published]
            now = world.t
            for i in seen:
                first_sight.setdefault(int(world.crowd.ids[i]), now)
            conf = [t for t in tracks if t.confirmed]
            for t in conf:
                confirmed_ids.add(t.id)
                if ep.static.clearance(t.x, t.y, 0.0, Footprint(0.01, 0.01)) < WALL_M:
                    on_walls.add(t.id)
            peds = world.crowd
            if conf and len(peds):
                cost = np.hypot(peds.pos[:, None, 0] - np.array([t.x for t in conf])[None],
                                peds.pos[:, None, 1] - np.array([t.y for t in conf])[None])
                rows, cols = linear_sum_assignment(np.where(cost <= MATCH_M, cost, 1e6))
                for i, j in zip(rows, cols):
                    if cost[i, j] > MATCH_M:
                        continue
                    pid, t = int(peds.ids[i]), conf[j]
                    ever_matched.add(t.id)
                    pos_err.append(cost[i, j])
                    if pid in first_sight:
                        confirmed_at.setdefault(pid, now)
                    ids = matched_ids.setdefault(pid, [])
                    if not ids or ids[-1] != t.id:
                        ids.append(t.id)
                    for lag in (0.5, 1.0):
                        key = (pid, lag)
                        if pid in first_sight and key not in vel_sampled and now >= first_sight[pid] + lag - 1e-9:
                            vel_sampled[key] = True
                            vel_err_at[lag].append(np.hypot(t.vx - peds.vel[i, 0], t.vy - peds.vel[i, 1]))
            for pid, seen in first_sight.items():
                for lag in (0.5, 1.0):
                    key = (pid, lag)
                    if key not in vel_sampled and now >= seen + lag - 1e-9:
                        vel_sampled[key] = True
                        misses[lag] += 1
        r = world.robot
        obs = Observation(t=world.t, pose=np.array(r.pose), velocity=np.array([r.v, r.w]),
                          goal=goal, path=ep.route, footprint=fp)
        cmd = driver.plan(obs)
        if world.ped_gaps.size and world.ped_gaps.min() < 0.5:
            cmd.v = cmd.w = 0.0  # keep the lidar out of people: the tracker is under test
        world.step(cmd.v, cmd.w, dt, ped_rng, place=follow(world.t + dt) if follow else None)
    minutes = ep.timeout_s / 60.0
    rmse = lambda e: float(np.sqrt(np.mean(np.square(e)))) if len(e) else None  # noqa: E731
    return {
        "scenario": name, "run": run, "seed": seed, "pedestrians": len(ep.pedestrians),
        "position_rmse_m": rmse(pos_err),
        "velocity_rmse_0_5s_mps": rmse(vel_err_at[0.5]), "velocity_rmse_1_0s_mps": rmse(vel_err_at[1.0]),
        "velocity_samples": {"0.5": len(vel_err_at[0.5]), "1.0": len(vel_err_at[1.0])},
        "velocity_misses": {"0.5": misses[0.5], "1.0": misses[1.0]},
        "id_switches": int(sum(max(len(v) - 1, 0) for v in matched_ids.values())),
        "matched_ids": {str(k): v for k, v in matched_ids.items()},
        "false_confirmed_per_min": len(confirmed_ids - ever_matched) / minutes,
        "confirmed_on_walls": len(on_walls - ever_matched),
        "time_to_confirm_s": [confirmed_at[p] - first_sight[p] for p in confirmed_at],
        "ms_per_scan_mean": float(np.mean(ms)), "ms_per_scan_p99": float(np.percentile(ms, 99)),
    }


def aggregate(episodes: list[dict]) -> dict:
    def pooled(key):
        vals = [e[key] for e in episodes if e[key] is not None]
        return float(np.sqrt(np.mean(np.square(vals)))) if vals else None

    ttc = [t for e in episodes for t in e["time_to_confirm_s"]]
    return {
        "episodes": len(episodes),
        "position_rmse_m": pooled("position_rmse_m"),
        "velocity_rmse_0_5s_mps": pooled("velocity_rmse_0_5s_mps"),
        "velocity_rmse_1_0s_mps": pooled("velocity_rmse_1_0s_mps"),
        "velocity_misses": {lag: sum(e["velocity_misses"][lag] for e in episodes) for lag in ("0.5", "1.0")},
        "id_switches": sum(e["id_switches"] for e in episodes),
        "false_confirmed_per_min": float(np.mean([e["false_confirmed_per_min"] for e in episodes])),
        "confirmed_on_walls": sum(e["confirmed_on_walls"] for e in episodes),
        "time_to_confirm_s_mean": float(np.mean(ttc)) if ttc else None,
        "time_to_confirm_s_max": float(np.max(ttc)) if ttc else None,
        "ms_per_scan_mean": float(np.mean([e["ms_per_scan_mean"] for e in episodes])),
        "ms_per_scan_p99": float(np.max([e["ms_per_scan_p99"] for e in episodes])),
    }


def _fmt(v, d=3):
    return "–" if v is None else f"{v:.{d}f}"


def run(args) -> int:
    results = {}
    seed = SPLITS[args.split] if args.split else args.seed
    follow = Path(args.follow) if args.follow else None
    if follow is not None:       # the drawing from the directory's name unless given
        if args.scenario:
            scenario, first = args.scenario[0], args.first_run
        elif RUN_DIR_NAME.match(follow.name):
            scenario, seed, first = drawing(follow, None, None, None)
        else:
            raise UserError(f"{follow}: not named <scenario>-<seed>-<run> as dompi bench live names "
                            "its run directories; give --scenario, --split (or --seed) and --first-run")
        args.scenario, args.first_run, args.runs = [scenario], first, 1
    elif not args.scenario:
        raise UserError("give --scenario, or --follow with a live run directory")
    print(f"tracker on {args.scans} scans, map {args.map}, batch seed {seed}, runs "
          f"{args.first_run}–{args.first_run + args.runs - 1}"
          + (f", the robot on the live trail of {follow}" if follow else ""))
    print("| scenario | runs | pos RMSE m | vel RMSE 0.5 s | vel RMSE 1.0 s | misses 0.5/1.0 s | "
          "ID switches | false conf/min | on walls | confirm s (mean/max) | ms/scan (mean/p99) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name in args.scenario:
        episodes = [run_episode(name, i, seed, args.scans, args.map == "on", follow)
                    for i in range(args.first_run, args.first_run + args.runs)]
        a = aggregate(episodes)
        results[name] = {"aggregate": a, "episodes": episodes}
        print(f"| {name} | {a['episodes']} | {_fmt(a['position_rmse_m'])} | "
              f"{_fmt(a['velocity_rmse_0_5s_mps'])} | {_fmt(a['velocity_rmse_1_0s_mps'])} | "
              f"{a['velocity_misses']['0.5']}/{a['velocity_misses']['1.0']} | {a['id_switches']} | "
              f"{a['false_confirmed_per_min']:.2f} | {a['confirmed_on_walls']} | "
              f"{_fmt(a['time_to_confirm_s_mean'], 2)}/{_fmt(a['time_to_confirm_s_max'], 2)} | "
              f"{a['ms_per_scan_mean']:.3f}/{a['ms_per_scan_p99']:.3f} |", flush=True)
    print(f"machine: {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps({"command": {"scenario": args.scenario, "runs": args.runs,
                                                           "first_run": args.first_run, "seed": seed,
                                                           "scans": args.scans, "map": args.map,
                                                           "follow": args.follow},
                                               "results": results},
                                              indent=1))
        print(f"wrote {args.json}")
    return 0
