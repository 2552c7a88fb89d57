"""How far behind the people a live run's tracks were when they reached the bus.

Each confirmed, moving track in ``tracks.npz`` (as ``dompi up``'s monitor kept them, on the sim's
clock) is matched to the nearest walking person in ``truth.npz`` at that time, and its offset
along that person's walk is read as time (ms; > 0: behind them). That is the lidar's sweep, the
tracker, the bus and the filter's own lag together: what the planner and the safety layer
plan on. The lockstep bench takes its scan, tracks and plan at one instant.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dompi.launch.monitor import TRACK_COLUMNS, read_tracks, read_truth

_X, _Y, _VX, _VY, _CONFIRMED = (TRACK_COLUMNS.index(c) for c in ("x", "y", "vx", "vy", "confirmed"))
MATCH_M = 1.0           # a track this near a person is theirs
WALKING_MPS = 0.5       # people slower than this give no time along their walk
MOVING_MPS = 0.3        # tracks reported slower than this are standing
SETTLE_S = 0.5          # the first half-second: the stack still starting


def track_lags(run_dir) -> np.ndarray | None:
    """The lag of every matched track report (s), or None without the run's records."""
    d = Path(run_dir)
    try:
        stamps, messages = read_tracks(d / "tracks.npz")
        trail, people = read_truth(d / "truth.npz")
    except (OSError, KeyError, ValueError):
        return None
    t_truth = trail[:, 0] if len(trail) else np.zeros(0)
    if len(t_truth) < 2 or not people.shape[1]:
        return np.zeros(0)
    out = []
    for at, rows in zip(stamps, messages):
        i = int(np.searchsorted(t_truth, at))
        if at < SETTLE_S or not len(rows) or i <= 0 or i >= len(t_truth) or t_truth[i] <= t_truth[i - 1]:
            continue
        a = (at - t_truth[i - 1]) / (t_truth[i] - t_truth[i - 1])
        now = people[i - 1] * (1.0 - a) + people[i] * a           # P×5: x, y, vx, vy, r
        for row in rows:
            x, y, vx, vy, confirmed = row[_X], row[_Y], row[_VX], row[_VY], row[_CONFIRMED]
            if not confirmed or np.hypot(vx, vy) < MOVING_MPS:
                continue
            gap = np.hypot(now[:, 0] - x, now[:, 1] - y)
            j = int(np.argmin(gap))
            speed = float(np.hypot(now[j, 2], now[j, 3]))
            if gap[j] > MATCH_M or speed < WALKING_MPS:
                continue
            out.append(float((now[j, :2] - (x, y)) @ now[j, 2:4]) / speed ** 2)
    return np.array(out)


def track_lag(run_dir) -> dict | None:
    """Median and p90 of :func:`track_lags` (ms) and how many reports; None where there are
    none to match (no walker, or no records)."""
    lags = track_lags(run_dir)
    if lags is None or not len(lags):
        return None
    return {"median_ms": round(float(np.median(lags)) * 1e3, 1),
            "p90_ms": round(float(np.percentile(lags, 90)) * 1e3, 1), "samples": int(len(lags))}
