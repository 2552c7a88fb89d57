"""Figures of a bench run: the paper's Fig. 3 layout, and one trajectory per planner."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # headless: files only

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle as CirclePatch  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from .batch import scenario_episode  # noqa: E402

PANELS = [
    ("collision_pct", "collision rate (%)"),
    ("success_pct", "arrival success rate (%)"),
    ("ate_m", "average tracking error (m)"),
    (("timing", "planner_ms_mean"), "average time per step (ms)"),
    ("min_ped_gap_m_mean", "min safety distance to people (m)"),
    ("min_static_clearance_m_mean", "min clearance to static obstacles (m)"),
]


def _value(row: dict, key):
    v = row[key[0]][key[1]] if isinstance(key, tuple) else row[key]
    return np.nan if v is None else v


def plot_figure(rows: list[dict], path: str) -> None:
    """Grouped bars: one panel per metric, scenarios along x, one bar per planner."""
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    planners = list(dict.fromkeys(r["planner"] for r in rows))
    fig, axes = plt.subplots(2, 3, figsize=(15, 8))
    width = 0.8 / max(len(planners), 1)
    x = np.arange(len(scenarios))
    for ax, (key, title) in zip(axes.flat, PANELS):
        for j, planner in enumerate(planners):
            vals = [next((_value(r, key) for r in rows
                          if r["scenario"] == s and r["planner"] == planner), np.nan)
                    for s in scenarios]
            ax.bar(x + (j - (len(planners) - 1) / 2) * width, vals, width, label=planner)
        ax.set_xticks(x, scenarios, rotation=15, fontsize=8)
        ax.set_title(title, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    axes.flat[0].legend(fontsize=8)
    runs = rows[0]["runs"] if rows else 0
    fig.suptitle(f"dompi bench scenarios: {runs} runs per scenario and planner")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _draw_world(ax, episode) -> None:
    for b in episode.static.boxes:
        ax.add_patch(Polygon(b.corners(), closed=True, color="0.35"))
    for c in episode.static.circles:
        ax.add_patch(CirclePatch((c.cx, c.cy), c.radius, color="0.35"))
    ax.plot(episode.route[:, 0], episode.route[:, 1], "k--", lw=0.8, label="reference path")
    ax.plot(*episode.goal[:2], "k*", ms=10)


def _draw_body(ax, state, people, length=0.6, width=0.5) -> None:
    """The robot's footprint at ``state`` (t, x, y, θ, …) and the people at that moment."""
    from dompi.geometry import rect_corners

    ax.add_patch(Polygon(rect_corners(state[1], state[2], state[3], length / 2, width / 2),
                         closed=True, fill=False, color="tab:blue", lw=1.2))
    for p in people:
        ax.add_patch(CirclePatch(p[:2], p[4], fill=False, color="tab:orange", lw=1.2))
    ax.text(state[1], state[2] + 0.45, f"closest, t = {state[0]:.1f} s", fontsize=7)


def plot_trajectories(episodes: list[dict], path: str, title: str | None = None) -> None:
    """One panel per scenario: its world, and the given run's trajectory of every planner (the
    robot's body drawn where it came closest to a person)."""
    scenarios = list(dict.fromkeys(e["scenario"] for e in episodes))
    fig, axes = plt.subplots(len(scenarios), 1, figsize=(10, 4 * len(scenarios)), squeeze=False)
    for ax, name in zip(axes[:, 0], scenarios):
        runs = [e for e in episodes if e["scenario"] == name and e["trajectory"] is not None]
        if not runs:
            continue
        first = runs[0]
        episode = scenario_episode(first["source"], first["seed"], first["run"])
        _draw_world(ax, episode)
        peds = first["pedestrian_tracks"]
        for e in runs:
            traj = e["trajectory"]
            ax.plot(traj[:, 1], traj[:, 2], lw=1.5, label=f"{e['planner']} ({e['outcome']})")
            if peds is not None and peds.size and len(peds) == len(traj):
                k = int(np.argmin(np.hypot(peds[:, :, 0] - traj[:, None, 1],
                                           peds[:, :, 1] - traj[:, None, 2]).min(1)))
                _draw_body(ax, traj[k], peds[k])
        if peds is not None and peds.size:
            for i in range(peds.shape[1]):
                ax.plot(peds[:, i, 0], peds[:, i, 1], ":", color="tab:red", lw=1)
                ax.add_patch(CirclePatch(peds[-1, i, :2], peds[-1, i, 4], fill=False, color="tab:red"))
        xmin, ymin, xmax, ymax = episode.static.bounds
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)
        ax.set_aspect("equal")
        ax.set_title(title or f"{name}, run {first['run']} (dotted red: pedestrians)", fontsize=10)
        ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
