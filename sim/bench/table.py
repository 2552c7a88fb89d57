"""``dompi bench table``: the paper's comparison, reproduced: four planners, the paper's scenarios.

DO-MPPI, standard MPPI, DWA and MPC, 50 seeded runs each (``--quick``: 10) on ``static``,
``same_direction_slow``, ``crossing_fast`` and ``crossing_walk``, on both cores. Writes
``OUT.json`` (aggregate and every episode), ``OUT.md`` (our table beside the paper's numbers),
``OUT.png`` (Fig. 3 layout) and ``OUT_trajectories.png``. The ordering of the planners is an
outcome: nothing here knows which one should win.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from .batch import aggregate, format_table, run_batch, to_json

SCENARIOS = ["static", "same_direction_slow", "crossing_fast", "crossing_walk"]
PLANNERS = ["do_mppi", "mppi", "dwa", "mpc"]

# What the paper reports (§3.1, Fig. 3 text, Table 2); None where it gives no number.
PAPER = {
    ("static", "do_mppi"): {"success_pct": 95.67, "min_gap_m": 0.58},
    ("same_direction_slow", "do_mppi"): {"success_pct": 97.0, "collision_pct": 3.0},
    ("same_direction_slow", "mpc"): {"success_pct": 62.0, "collision_pct": 34.0},
    ("crossing_fast", "do_mppi"): {"success_pct": 93.0, "collision_pct": 6.0},
    ("crossing_fast", "mppi"): {"collision_pct": 46.0},
    ("crossing_fast", "mpc"): {"success_pct": 28.0, "collision_pct": 68.0},
    ("crossing_walk", "do_mppi"): {"response_s": "0.15–0.22", "min_gap_m": 0.85},
    ("crossing_walk", "dwa"): {"response_s": "0.85–1.12", "min_gap_m": 0.28},
}


def _v(x, d=2):
    return "–" if x is None else (x if isinstance(x, str) else f"{x:.{d}f}")


def comparison(rows: list[dict]) -> str:
    out = ["| scenario | planner | success % (ours / paper) | collision % (ours / paper) | "
           "min gap m (ours mean / paper) | response s (ours mean / paper) |",
           "|---|---|---|---|---|---|"]
    for r in rows:
        p = PAPER.get((r["scenario"], r["planner"]), {})
        gap = r["min_ped_gap_m_mean"] if r["min_ped_gap_m_mean"] is not None else r["min_static_clearance_m_mean"]
        out.append(f"| {r['scenario']} | {r['planner']} | {r['success_pct']:.1f} / {_v(p.get('success_pct'), 1)} | "
                   f"{r['collision_pct']:.1f} / {_v(p.get('collision_pct'), 1)} | "
                   f"{_v(gap)} / {_v(p.get('min_gap_m'))} | "
                   f"{_v(r['response_time_s_mean'])} / {_v(p.get('response_s'))} |")
    return "\n".join(out)


def run(args) -> int:
    from .plots import plot_figure, plot_trajectories

    runs = args.runs or (10 if args.quick else 50)
    scenarios = args.scenario or SCENARIOS
    planners = args.planner or PLANNERS
    workers = args.workers or min(os.cpu_count() or 1, 2)
    t0 = time.perf_counter()
    episodes = run_batch(scenarios, planners, runs, args.seed, workers, args.tracks,
                         progress=not args.no_progress, safety=args.safety == "on")
    minutes = (time.perf_counter() - t0) / 60
    rows = aggregate(episodes)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    command = " ".join(["dompi bench table"] + sys.argv[3:])
    header = (f"Reproduced with `{command}` in {minutes:.1f} min on {os.cpu_count()} cores "
              f"({workers} workers), seed {args.seed}, {runs} runs per scenario and planner, "
              f"tracks: {args.tracks}, safety layer {args.safety}.\n")
    md = header + "\n## Beside the paper\n\n" + comparison(rows) + "\n\n## All metrics\n" + format_table(rows) + "\n"
    out.with_suffix(".md").write_text(md)
    out.with_suffix(".json").write_text(to_json(episodes, rows, {
        "scenario": scenarios, "planner": planners, "runs": runs, "seed": args.seed,
        "tracks": args.tracks, "minutes": minutes}))
    plot_figure(rows, str(out.with_suffix(".png")))
    plot_trajectories([e.to_dict() for e in episodes if e.run == 0],
                      str(out.with_name(out.name + "_trajectories.png")))
    print(md)
    print(f"wrote {out}.md, .json, .png and {out.name}_trajectories.png")
    return 0
