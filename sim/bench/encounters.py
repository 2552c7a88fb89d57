"""``dompi bench encounters``: the encounter suite, with the tracker in the loop.

Every family of sim/encounters/ (or those named), N runs each on one split of the seeds, with
the service's planner and the safety layer between it and the robot, as on the robot. The
tracker and the planner get what the robot has: the simulated scan, the odometry (the true
pose: the sim has no slip), the building's map (walls, shelves, occluders) and the route a
global planner would give (``--map off``: neither, only the goal, as the live bench runs); never
the people's true positions. Writes OUT.md (the table),
OUT.json (aggregate and every episode) and OUT_<family>.png (each family's worst run).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from ..encounters import SPLITS, key, names
from .batch import _mean, _safety_share, run_batch, to_json
from .result import EpisodeResult
from dompi.errors import UserError
from dompi.msgs import SAFETY_LIMITING

QUICK_RUNS = 8


def default_planner() -> str:
    """The variant the planner service runs (planner.service.variant)."""
    from dompi.config import load

    from services.planner.params import PlannerParams

    return load().section("planner", PlannerParams).service.variant


def severity(e: EpisodeResult) -> tuple:
    """Worse first: an active contact, a passive one, a static one, a timeout, then the gap."""
    kind = e.collision_kind
    rank = {"active": 0, "passive": 1, "static": 2}.get(kind, 3 if e.outcome == "timeout" else 4)
    gap = e.min_ped_gap_m if e.min_ped_gap_m is not None else np.inf
    return (rank, gap)


def aggregate(episodes: list[EpisodeResult]) -> list[dict]:
    """One row per family: the issue's metrics (see sim/bench/metrics.py for each definition)."""
    groups: dict[str, list[EpisodeResult]] = {}
    for e in episodes:
        groups.setdefault(e.scenario, []).append(e)
    rows = []
    for family, eps in groups.items():
        n = len(eps)

        def pct(pred):
            return 100.0 * sum(bool(pred(e)) for e in eps) / n

        ratios = [e.time_to_goal_s / e.meta["free_path_s"] for e in eps
                  if e.success and e.meta]
        # a response time only where the person was out of sight at the start (emergence)
        responses = [e.response_time_s for e in eps
                     if e.response_time_s is not None and (e.first_sight_s or 0.0) > 0.0]
        gaps = [e.min_ped_gap_m for e in eps if e.min_ped_gap_m is not None]
        steps = np.concatenate([e.planner_step_ms for e in eps]) if eps else np.zeros(0)
        worst = min(eps, key=severity)
        rows.append({
            "family": family, "runs": n,
            "success_pct": pct(lambda e: e.success),
            "active_collision_pct": pct(lambda e: e.collision_kind == "active"),
            "passive_collision_pct": pct(lambda e: e.collision_kind == "passive"),
            "static_collision_pct": pct(lambda e: e.collision_kind == "static"),
            "timeout_pct": pct(lambda e: e.outcome == "timeout"),
            "frozen_runs_pct": pct(lambda e: (e.frozen_s or 0.0) > 0.0),
            "frozen_s_mean": _mean(e.frozen_s for e in eps),
            "time_ratio_mean": _mean(ratios),
            "min_ped_gap_m_mean": _mean(gaps),
            "min_ped_gap_m_worst": float(min(gaps)) if gaps else None,
            "response_time_s_mean": _mean(responses),
            "response_time_s_max": float(max(responses)) if responses else None,
            "responses": len(responses),
            "safety_limited_pct": _safety_share(eps, SAFETY_LIMITING),
            "contacts_judged": sum(e.foresight is not None for e in eps),
            "contacts_unavoidable": sum(bool(e.foresight) and e.foresight["avoidable"] is False
                                        for e in eps),
            "contacts_undecided": sum(bool(e.foresight) and e.foresight["avoidable"] is None
                                      for e in eps),
            "errors": sum(e.outcome == "error" for e in eps),
            "worst_run": worst.run,
            "timing": {"planner_ms_mean": float(steps.mean()) if steps.size else None,
                       "planner_ms_p99": float(np.percentile(steps, 99)) if steps.size else None},
        })
    return rows


def _f(v, d=1) -> str:
    return "–" if v is None else f"{v:.{d}f}"


def _judged(r: dict) -> str:
    """'1 of 3 (1 undecided)': the contacts foresight found unavoidable, of those judged."""
    if not r.get("contacts_judged"):
        return "–"
    undecided = f" ({r['contacts_undecided']} undecided)" if r["contacts_undecided"] else ""
    return f"{r['contacts_unavoidable']} of {r['contacts_judged']}{undecided}"


def format_table(rows: list[dict], title: str) -> str:
    out = [f"### {title}", "",
           "| family | runs | success % | active % | passive % | static % | timeout % | "
           "frozen runs % (mean s) | time / free-path time | min gap m (mean / worst) | "
           "response s (mean / max, n) | safety limits % | ms/step p99 | "
           "contacts no robot could avoid (judged) |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        label = r["family"] + (f" ({r['errors']} errors)" if r["errors"] else "")
        out.append(
            f"| {label} | {r['runs']} | {r['success_pct']:.1f} | {r['active_collision_pct']:.1f} | "
            f"{r['passive_collision_pct']:.1f} | {r['static_collision_pct']:.1f} | "
            f"{r['timeout_pct']:.1f} | {r['frozen_runs_pct']:.1f} ({_f(r['frozen_s_mean'], 2)}) | "
            f"{_f(r['time_ratio_mean'], 2)} | {_f(r['min_ped_gap_m_mean'], 2)} / "
            f"{_f(r['min_ped_gap_m_worst'], 2)} | {_f(r['response_time_s_mean'], 2)} / "
            f"{_f(r['response_time_s_max'], 2)}, {r['responses']} | "
            f"{_f(r['safety_limited_pct'])} | {_f(r['timing']['planner_ms_p99'], 2)} | "
            f"{_judged(r)} |")
    return "\n".join(out)


def plot_worst(episodes: list[EpisodeResult], rows: list[dict], out_stem: str) -> list[str]:
    """One figure per family: its worst run, the robot's path and every person's."""
    from .plots import plot_trajectories

    written = []
    for r in rows:
        worst = [e.to_dict() for e in episodes if e.scenario == r["family"] and e.run == r["worst_run"]]
        safe = r["family"].replace(" ", "_").replace("(", "").replace(")", "")
        path = f"{out_stem}_{safe}.png"
        plot_trajectories(worst, path, title=f"{r['family']}: the worst run ({r['worst_run']})")
        written.append(path)
    return written


def judge_contacts(episodes: list[EpisodeResult], workers: int, progress: bool) -> None:
    """Every contact with blind people, judged with foresight (sim/bench/foresight.py): could a
    robot at the planner's limits, knowing their whole future, have avoided it?"""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from . import foresight
    from .batch import _progress

    contacts = [e for e in episodes if e.collision_kind in ("active", "passive")
                and e.meta.get("people") == "blind"]
    tasks = [(e.source, e.seed, e.run, e.sim_time_s) for e in contacts]
    if not tasks:
        return
    bar = _progress(len(tasks), progress)
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        for e, verdict in zip(contacts, pool.map(foresight.judge, tasks)):
            e.foresight = verdict
            bar.update(1)
    bar.close()


def run(args) -> int:
    families = args.family or names()
    runs = args.runs or (QUICK_RUNS if args.quick else 50)
    planner = args.planner or default_planner()
    seed = SPLITS[args.split]
    workers = args.workers or min(os.cpu_count() or 1, 2)
    ranges = args.ranges
    if ranges and args.split != "dev":
        raise UserError("--ranges narrows the draw for a dev probe: it needs --split dev (the eval "
                        "split is families.yaml's own draw)")
    keys = [key(f, args.people, ranges) for f in families]
    episodes = run_batch(keys, [planner], runs, seed, workers, args.tracks,
                         progress=not args.no_progress, safety=args.safety == "on", keep_all=True,
                         known_map=args.map == "on")
    if args.foresight:
        judge_contacts(episodes, workers, not args.no_progress)
    rows = aggregate(episodes)
    title = (f"{planner}, {args.people} people, tracks: {args.tracks}, safety layer {args.safety}, "
             + ("no map (the goal only, as live), " if args.map == "off" else "")
             + f"{args.split} split (batch seed {seed}), {runs} runs per family"
             + (f", ranges from {ranges}" if ranges else ""))
    table = format_table(rows, title)
    print(table)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".md").write_text(table + "\n")
    command = {"family": families, "runs": runs, "split": args.split, "seed": seed,
               "people": args.people, "tracks": args.tracks, "planner": planner,
               "safety": args.safety, "map": args.map, "foresight": args.foresight,
               "ranges": ranges or None}
    out.with_suffix(".json").write_text(to_json(episodes, rows, command))
    figures = [] if args.no_plot else plot_worst(episodes, rows, str(out))
    print(f"\nwrote {out.with_suffix('.md')}, {out.with_suffix('.json')}"
          + (f" and {len(figures)} figures ({figures[0]} …)" if figures else ""), file=sys.stderr)
    return 0

