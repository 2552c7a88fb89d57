"""``dompi bench scenarios``: many episodes over scenarios × planners, on every core.

Episode ``i`` of a scenario is the same for every planner (same pedestrians, same noise), so the
comparison is paired. Workers are spawned processes (never forked); results are put back in
(scenario, planner, run) order, so the JSON does not depend on which worker finished first. Every
number outside each record's "timing" is identical for the same seed, bit for bit.
"""

from __future__ import annotations

import functools
import json
import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from dompi.msgs import SAFETY_LIMITING

from ..config import SimConfig, load_config
from .episode import run_episode, stream
from .registry import make_planner, make_tracks
from .result import EpisodeResult


@functools.lru_cache(maxsize=64)
def _scenario(name_or_path: str):
    """A scenario file by name or path, or an encounter family (``encounter:NAME[+reactive]``)."""
    from ..encounters import load

    return load(name_or_path)


def scenario_episode(name_or_path: str, seed: int, run: int):
    """Episode ``run`` of a scenario or family under the batch seed: the same for every planner."""
    return _scenario(name_or_path).draw(seed, run)


@functools.lru_cache(maxsize=1)
def _config() -> SimConfig:
    return load_config()


@functools.lru_cache(maxsize=1)
def _safety_params():
    from dompi.config import load
    from dompi.safety import SafetyParams

    return load().section("safety", SafetyParams)


def run_one(task: tuple) -> EpisodeResult:
    """One episode in a worker: (scenario, planner, run, seed, tracks, keep_trajectory, safety,
    known_map)."""
    scenario_name, planner_name, run, seed, tracks, keep, safety, known_map = task
    episode = scenario_episode(scenario_name, seed, run)
    planner = None
    try:
        planner = make_planner(planner_name)
        result = run_episode(episode, planner, make_tracks(tracks, known_map), run, seed, _config(),
                             record=keep, safety=_safety_params() if safety else None,
                             known_map=known_map)
    except Exception as exc:  # one planner crash must not lose the batch: it is a result
        import traceback

        return EpisodeResult.failed(scenario_name, planner_name, run, seed, tracks, safety, exc,
                                    traceback.format_exc(), known_map)
    finally:
        if planner is not None and hasattr(planner, "close"):
            planner.close()
    result.planner, result.run, result.tracks, result.safety_layer = planner_name, run, tracks, safety
    result.source, result.meta, result.known_map = scenario_name, episode.meta, known_map
    if not keep:
        result.trajectory = result.pedestrian_tracks = None
    return result


def run_batch(scenarios: list[str], planners: list[str], runs: int, seed: int, workers: int,
              tracks: str = "truth", progress: bool = True, safety: bool = False,
              keep_all: bool = False, first_run: int = 0, known_map: bool = True) -> list[EpisodeResult]:
    """Every (scenario, planner, run) episode, runs ``first_run`` on; trajectories kept for the
    first run only (for plots), or for every run with ``keep_all``. ``safety`` puts the safety
    layer (config ``safety``) between each planner and the robot. ``known_map`` False: neither
    the planner nor the tracker has the building's map, and the planner has only the goal, no
    route (as the live bench runs)."""
    _config()  # fail on a bad parameter, file or name before starting any worker
    if safety:
        _safety_params()
    for s in scenarios:
        _scenario(s)
    for p in planners:
        make_planner(p)
    make_tracks(tracks)
    tasks = [(s, p, r, seed, tracks, keep_all or r == first_run, safety, known_map)
             for s in scenarios for p in planners for r in range(first_run, first_run + runs)]
    results: dict[tuple, EpisodeResult] = {}
    bar = _progress(len(tasks), progress)
    if workers <= 1:
        for t in tasks:
            results[t[:3]] = run_one(t)
            bar.update(1)
    else:
        ctx = multiprocessing.get_context("spawn")
        threads = max(1, (os.cpu_count() or 1) // workers)
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker,
                                 initargs=(threads,)) as pool:
            futures = {pool.submit(run_one, t): t for t in tasks}
            for f in as_completed(futures):
                results[futures[f][:3]] = f.result()
                bar.update(1)
    bar.close()
    ordered = [results[t[:3]] for t in tasks]
    for e in ordered:
        if e.outcome == "error":
            print(f"ERROR in {e.scenario} / {e.planner} run {e.run}: {e.error}\n"
                  f"{e.traceback}", file=sys.stderr)
    return ordered


def _init_worker(threads: int) -> None:
    """Share the cores between workers: each planner's compiled kernels get their part."""
    import numba

    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc="episodes", unit="ep", disable=not enabled, file=sys.stderr,
                dynamic_ncols=True)


def _mean(values) -> float | None:
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else None


def aggregate(episodes: list[EpisodeResult]) -> list[dict]:
    """One row per (scenario, planner): rates in %, means over episodes, pooled step times."""
    groups: dict[tuple, list[EpisodeResult]] = {}
    for e in episodes:
        groups.setdefault((e.scenario, e.planner), []).append(e)
    rows = []
    for (scenario, planner), eps in groups.items():
        steps = np.concatenate([e.planner_step_ms for e in eps]) if eps else np.zeros(0)
        gaps = [e.min_ped_gap_m for e in eps if e.min_ped_gap_m is not None]
        responses = [e.response_time_s for e in eps if e.response_time_s is not None]
        rows.append({
            "scenario": scenario,
            "planner": planner,
            "runs": len(eps),
            "success_pct": 100.0 * sum(e.success for e in eps) / len(eps),
            "collision_pct": 100.0 * sum(e.collision for e in eps) / len(eps),
            "active_collision_pct": _pct(eps, lambda e: e.collision_kind == "active"),
            "passive_collision_pct": _pct(eps, lambda e: e.collision_kind == "passive"),
            "static_collision_pct": _pct(eps, lambda e: e.collision_kind == "static"),
            "safety_limited_pct": _safety_share(eps, SAFETY_LIMITING),
            "safety_slowdown_pct": _safety_share(eps, ("slowdown",)),
            "safety_interventions_mean": _mean((e.safety or {}).get("interventions")
                                               for e in eps if e.safety),
            "ate_m": _mean(e.ate_m for e in eps),
            "time_to_goal_s": _mean(e.time_to_goal_s for e in eps),
            "path_length_m": _mean(e.path_length_m for e in eps),
            "min_ped_gap_m_mean": _mean(gaps),
            "min_ped_gap_m_worst": float(min(gaps)) if gaps else None,
            "min_ped_center_m_mean": _mean(e.min_ped_center_m for e in eps),
            "min_static_clearance_m_mean": _mean(e.min_static_clearance_m for e in eps),
            "response_time_s_mean": _mean(responses),
            "response_time_s_max": float(max(responses)) if responses else None,
            "responses": len(responses),
            "errors": sum(e.outcome == "error" for e in eps),
            "timing": {
                "planner_ms_mean": float(steps.mean()) if steps.size else None,
                "planner_ms_p99": float(np.percentile(steps, 99)) if steps.size else None,
                "harness_fraction_mean": _mean(e.timing.harness_fraction for e in eps),
            },
        })
    return rows


def _pct(eps, pred) -> float:
    return 100.0 * sum(bool(pred(e)) for e in eps) / len(eps)


def _safety_share(eps, actions) -> float | None:
    """Share of control steps (pooled) in which the safety layer took one of ``actions``."""
    with_layer = [e for e in eps if e.safety]
    if not with_layer:
        return None
    total = sum(e.steps for e in with_layer)
    hit = sum(e.steps * sum(e.safety["pct"].get(a, 0.0) for a in actions) / 100.0 for e in with_layer)
    return 100.0 * hit / max(total, 1)


def _fmt(v, digits=2) -> str:
    return "–" if v is None else f"{v:.{digits}f}"


def format_table(rows: list[dict]) -> str:
    out = []
    for scenario in dict.fromkeys(r["scenario"] for r in rows):
        out += [f"\n### {scenario}\n",
                "| planner | runs | success % | collision % (active / passive / static) | ATE m | "
                "ms/step mean | ms/step p99 | min gap to people m (mean / worst) | "
                "min static clearance m | response s (mean / max) | safety limits % of steps |",
                "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            if r["scenario"] != scenario:
                continue
            t = r["timing"]
            label = r["planner"] + (f" ({r['errors']} errors)" if r.get("errors") else "")
            out.append(
                f"| {label} | {r['runs']} | {r['success_pct']:.1f} | {r['collision_pct']:.1f} "
                f"({r['active_collision_pct']:.1f} / {r['passive_collision_pct']:.1f} / "
                f"{r['static_collision_pct']:.1f}) | "
                f"{_fmt(r['ate_m'], 3)} | {_fmt(t['planner_ms_mean'], 3)} | {_fmt(t['planner_ms_p99'], 3)} | "
                f"{_fmt(r['min_ped_gap_m_mean'])} / {_fmt(r['min_ped_gap_m_worst'])} | "
                f"{_fmt(r['min_static_clearance_m_mean'])} | "
                f"{_fmt(r['response_time_s_mean'])} / {_fmt(r['response_time_s_max'])} | "
                f"{_fmt(r['safety_limited_pct'], 1)} |")
    return "\n".join(out)


PER_STEP = frozenset({"trajectory", "pedestrian_tracks", "planner_step_ms"})


def to_json(episodes: list[EpisodeResult], rows: list[dict], args: dict) -> str:
    """Aggregate and every episode; per-step arrays are left out (trajectories go to the plot)."""
    clean = [e.to_dict(skip=PER_STEP) for e in episodes]
    doc = {"command": args, "machine": {"cpu_count": os.cpu_count()},
           "aggregate": rows, "episodes": clean}
    return json.dumps(doc, indent=1, sort_keys=True)


def run(args) -> int:
    from .plots import plot_figure, plot_trajectories

    workers = args.workers or min(os.cpu_count() or 1, 2)
    safety = args.safety == "on"
    episodes = run_batch(args.scenario, args.planner, args.runs, args.seed, workers, args.tracks,
                         progress=not args.no_progress, safety=safety)
    rows = aggregate(episodes)
    print(format_table(rows))
    command = {"scenario": args.scenario, "planner": args.planner, "runs": args.runs,
               "seed": args.seed, "tracks": args.tracks, "safety": args.safety}
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(to_json(episodes, rows, command))
        print(f"\nwrote {args.json}")
    if args.plot:
        plot_figure(rows, args.plot)
        traj = str(Path(args.plot).with_name(Path(args.plot).stem + "_trajectories.png"))
        plot_trajectories([e.to_dict() for e in episodes if e.run == 0], traj)
        print(f"wrote {args.plot} and {traj}")
    return 0
