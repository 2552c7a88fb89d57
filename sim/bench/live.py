"""``dompi bench live``: the robot as users run it, episode by episode, beside the lockstep bench.

Each episode is a whole ``dompi up --sim`` (the router, the real-time sim, the lidar, tracker,
planner and base-bridge services as processes, on the wall clock, no map, the planner service's
own variant) for one drawing of a scenario: batch seed S, run R, the very episode the lockstep
bench draws for (S, R). Its result comes from the sim's ground truth (``sim/truth``, recorded by
``dompi up`` in the run directory): success (the goal within tolerance, no contact), contact,
time to the goal, path length, the closest a person came, how often the safety layer limited
the robot, how far behind the people its tracks were (sim/bench/track_lag.py), and the planner's
cycle times after its warm-up, beside the share of the host's CPU
time that its hypervisor stole over the episode (a virtual machine's neighbours: every process
of the stack stalls at once, and a planner cycle that waited counts as slow). The same
episodes then run in the lockstep simulator with the tracker in the loop (``--lockstep
tracker``, the default) so the two stand side by side in one table: the live number first, the
lab number beside it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import psutil

from dompi.launch.monitor import read_truth
from dompi.msgs import SAFETY_LIMITING

from ..encounters import SPLITS
from .batch import PER_STEP, _fmt, _mean, _safety_share, run_batch, scenario_episode
from .encounters import default_planner
from .result import EpisodeResult
from .track_lag import track_lag

DEFAULT_SCENARIOS = ("static", "same_direction_slow", "crossing_fast", "crossing_walk")


def run_live_episode(scenario: str, seed: int, run: int, out_dir: Path, timeout_s: float) -> dict:
    """One ``dompi up --sim`` episode; its outcome with the ground truth's trail attached."""
    run_dir = out_dir / f"{Path(scenario).stem}-{seed}-{run}"
    argv = [sys.executable, "-m", "dompi", "up", "--sim", "--scenario", scenario, "--seed", str(seed),
            "--run", str(run), "--until-goal", "--quiet", "--port", "0", "--run-dir", str(run_dir)]
    episode = scenario_episode(scenario, seed, run)
    # the stack's start-up, the episode's own limit, the shutdown: past that it hangs
    limit = timeout_s or (episode.timeout_s + 90.0)
    argv += ["--timeout", f"{episode.timeout_s + 60.0:g}"]
    cpu0 = psutil.cpu_times()
    with open(run_dir.with_suffix(".log"), "wb") as log:
        try:
            rc = subprocess.run(argv, stdout=log, stderr=subprocess.STDOUT, timeout=limit).returncode
        except subprocess.TimeoutExpired:
            rc = None
    host = _host_cpu(cpu0, psutil.cpu_times())
    try:
        outcome = json.loads((run_dir / "outcome.json").read_text())
    except (OSError, ValueError):
        outcome = {"reached": False, "collided": False, "reason": f"dompi up wrote no outcome (exit {rc})"}
    trail = people = None
    try:
        trail, people = read_truth(run_dir / "truth.npz")
    except (OSError, KeyError, ValueError):
        pass
    # the goal within the episode's own time limit counts, as in the lockstep bench
    in_time = outcome.get("time_s") is not None and outcome["time_s"] <= episode.timeout_s
    success = bool(outcome.get("reached")) and not outcome.get("collided") and in_time
    return {
        "scenario": episode.name, "source": scenario, "seed": seed, "run": run, "bench": "live",
        "success": success, "collision": bool(outcome.get("collided")),
        "outcome": "success" if success else ("collision" if outcome.get("collided") else
                                              ("timeout" if outcome.get("reached") is False
                                               or not in_time else "error")),
        "reason": outcome.get("reason"), "exit": rc,
        "time_to_goal_s": outcome.get("time_s") if success else None,
        "path_length_m": outcome.get("path_length_m"),
        "min_ped_gap_m": outcome.get("min_distance_m"),
        "safety_limits": outcome.get("safety_limits"),
        "startup_s": outcome.get("startup_s"),
        "restarts": outcome.get("restarts") or {},
        "planner_cycles": outcome.get("planner_cycles"),
        "host_cpu": host,
        "track_lag": track_lag(run_dir),
        "trajectory": trail, "pedestrian_tracks": people if people is not None and people.size else None,
        "run_dir": str(run_dir),
    }


def _host_cpu(before, after) -> dict:
    """The whole host's CPU time over an episode, in % of all cores: busy, and stolen by the
    hypervisor (``steal``, Linux; 0 where the platform does not count it). Linux already counts
    ``guest`` and ``guest_nice`` inside ``user`` and ``nice``, so they are not added twice."""
    d = {f: getattr(after, f) - getattr(before, f) for f in before._fields}
    total = sum(v for f, v in d.items() if f not in ("guest", "guest_nice"))
    if total <= 0:
        return {"busy_pct": None, "steal_pct": None}
    idle = d.get("idle", 0.0) + d.get("iowait", 0.0)
    return {"busy_pct": round(100.0 * (total - idle) / total, 1),
            "steal_pct": round(100.0 * d.get("steal", 0.0) / total, 1)}


def _live_row(eps: list[dict]) -> dict:
    gaps = [e["min_ped_gap_m"] for e in eps if e["min_ped_gap_m"] is not None]
    cycles = [e["planner_cycles"] for e in eps if e.get("planner_cycles")]
    lags = [e["track_lag"] for e in eps if e.get("track_lag")]
    return {
        "runs": len(eps),
        "success_pct": 100.0 * sum(e["success"] for e in eps) / len(eps),
        "collision_pct": 100.0 * sum(e["collision"] for e in eps) / len(eps),
        "time_to_goal_s": _mean(e["time_to_goal_s"] for e in eps if e["time_to_goal_s"] is not None),
        "path_length_m": _mean(e["path_length_m"] for e in eps if e["path_length_m"] is not None),
        "min_ped_gap_m_worst": float(min(gaps)) if gaps else None,
        "safety_limits_mean": _mean(e["safety_limits"] for e in eps if e["safety_limits"] is not None),
        "restarts": sum(sum(e["restarts"].values()) for e in eps),
        "planner_cycle_p99_ms_max": max((c["cycle_p99_ms"] for c in cycles), default=None),
        "planner_cycle_max_ms": max((c["cycle_max_ms"] for c in cycles), default=None),
        "planner_slow_cycles": sum(c["slow_cycles"] for c in cycles) if cycles else None,
        "host_steal_pct_max": max((e["host_cpu"]["steal_pct"] for e in eps
                                   if e["host_cpu"]["steal_pct"] is not None), default=None),
        # the runs' own medians, and the worst run's p90
        "track_lag_ms_median": (float(np.median([lag["median_ms"] for lag in lags])) if lags else None),
        "track_lag_ms_p90_max": max((lag["p90_ms"] for lag in lags), default=None),
    }


def _lockstep_row(eps: list[EpisodeResult]) -> dict:
    gaps = [e.min_ped_gap_m for e in eps if e.min_ped_gap_m is not None]
    return {
        "runs": len(eps),
        "success_pct": 100.0 * sum(e.success for e in eps) / len(eps),
        "collision_pct": 100.0 * sum(e.collision for e in eps) / len(eps),
        "time_to_goal_s": _mean(e.time_to_goal_s for e in eps),
        "path_length_m": _mean(e.path_length_m for e in eps),
        "min_ped_gap_m_worst": float(min(gaps)) if gaps else None,
        "safety_limited_pct": _safety_share(eps, SAFETY_LIMITING),
    }


def format_table(rows: list[dict], title: str) -> str:
    out = [f"### {title}\n",
           "| scenario | bench | runs | success % | collision % | time to goal s | path m | "
           "closest person m | tracks behind people ms (median / p90) | "
           "planner cycle p99 / max ms (slow) | host CPU stolen % (worst) |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        live, lab = r["live"], r["lockstep"]
        cyc = (f"{_fmt(live['planner_cycle_p99_ms_max'], 1)} / {_fmt(live['planner_cycle_max_ms'], 1)} "
               f"({live['planner_slow_cycles'] if live['planner_slow_cycles'] is not None else '–'})")
        lag = (f"{_fmt(live.get('track_lag_ms_median'), 0)} / {_fmt(live.get('track_lag_ms_p90_max'), 0)}"
               if live.get("track_lag_ms_median") is not None else "–")
        out.append(f"| {r['scenario']} | **live** | {live['runs']} | **{live['success_pct']:.0f}** | "
                   f"**{live['collision_pct']:.0f}** | {_fmt(live['time_to_goal_s'], 1)} | "
                   f"{_fmt(live['path_length_m'], 1)} | {_fmt(live['min_ped_gap_m_worst'])} | {lag} | "
                   f"{cyc} | {_fmt(live['host_steal_pct_max'], 1)} |")
        if lab is not None:
            out.append(f"| | lockstep ({r['lockstep_tracks']}) | {lab['runs']} | {lab['success_pct']:.0f} | "
                       f"{lab['collision_pct']:.0f} | {_fmt(lab['time_to_goal_s'], 1)} | "
                       f"{_fmt(lab['path_length_m'], 1)} | {_fmt(lab['min_ped_gap_m_worst'])} | 0 | – | – |")
    return "\n".join(out)


def plot_live(episodes: list[dict], lockstep: list[EpisodeResult], path: str, run: int = 0) -> None:
    """One run of every scenario: the live robot's ground-truth path beside the lockstep one."""
    from .plots import plot_trajectories

    both = []
    for e in episodes:
        if e["run"] == run and e["trajectory"] is not None:
            both.append(dict(e, planner="live"))
    for e in lockstep:
        if e.run == run and e.trajectory is not None:
            both.append(dict(e.to_dict(), planner="lockstep", pedestrian_tracks=None))
    if both:
        plot_trajectories(both, path, title=None)


def run(args) -> int:
    from tqdm import tqdm

    scenarios = args.scenario or list(DEFAULT_SCENARIOS)
    seed = SPLITS[args.split]
    planner = default_planner()
    for s in scenarios:
        scenario_episode(s, seed, 0)      # a bad name or file is one line before anything starts
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    work = Path(args.run_dir or tempfile.mkdtemp(prefix="dompi-bench-live-"))
    work.mkdir(parents=True, exist_ok=True)
    first = args.first_run
    tasks = [(s, r) for s in scenarios for r in range(first, first + args.runs)]
    episodes = []
    bar = tqdm(total=len(tasks), desc="live episodes", unit="ep", disable=args.no_progress,
               file=sys.stderr)
    for s, r in tasks:
        e = run_live_episode(s, seed, r, work, args.episode_timeout)
        episodes.append(e)
        bar.set_postfix_str(f"{e['scenario']} run {r}: {e['outcome']}")
        bar.update(1)
    bar.close()
    lockstep = []
    if args.lockstep != "off":
        workers = args.workers or min(os.cpu_count() or 1, 2)
        lockstep = run_batch(scenarios, [planner], args.runs, seed, workers, args.lockstep,
                             progress=not args.no_progress, safety=True, first_run=first)
    rows = []
    for s in scenarios:
        live = [e for e in episodes if e["source"] == s]
        lab = [e for e in lockstep if e.source == s]
        rows.append({"scenario": live[0]["scenario"], "source": s, "live": _live_row(live),
                     "lockstep": _lockstep_row(lab) if lab else None, "lockstep_tracks": args.lockstep})
    title = (f"{planner}, live stack (no map, tracker in the loop) and lockstep, {args.split} split "
             f"(batch seed {seed}), {args.runs} runs per scenario"
             + (f" (runs {first}–{first + args.runs - 1})" if first else ""))
    table = format_table(rows, title)
    print(table)
    out.with_suffix(".md").write_text(table + "\n")
    doc = {"command": {"scenario": scenarios, "runs": args.runs, "first_run": first,
                       "split": args.split, "seed": seed,
                       "planner": planner, "lockstep": args.lockstep},
           "machine": {"cpu_count": os.cpu_count()}, "aggregate": rows,
           "live": [{k: v for k, v in e.items() if k not in PER_STEP} for e in episodes],
           "lockstep": [e.to_dict(skip=PER_STEP) for e in lockstep]}
    out.with_suffix(".json").write_text(json.dumps(doc, indent=1, sort_keys=True, default=str))
    if not args.no_plot:
        plot_live(episodes, lockstep, str(out) + f"_run{first}.png", first)
    print(f"\nwrote {out.with_suffix('.md')}, {out.with_suffix('.json')}; run directories in {work}",
          file=sys.stderr)
    failed = [e for e in episodes if e["outcome"] == "error"]
    return 1 if failed else 0
