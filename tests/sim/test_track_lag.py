"""The live bench's track lag on constructed run records: a track kept 80 ms behind a walker
reads 80 ms; standing people, unconfirmed tracks and the stack's first half-second do not
count; a run without records has none."""

from __future__ import annotations

import numpy as np
import pytest

from dompi.launch.monitor import TRACK_COLUMNS
from sim.bench.track_lag import track_lag, track_lags


def _records(run_dir, lag_s: float, speed: float = 1.2) -> None:
    t = np.arange(0.0, 6.0, 0.02)
    walker = np.column_stack([speed * t, np.full_like(t, 2.0), np.full_like(t, speed),
                              np.zeros_like(t), np.full_like(t, 0.25)])
    stander = np.column_stack([np.full_like(t, 3.0), np.full_like(t, -2.0), np.zeros((len(t), 2)),
                               np.full_like(t, 0.25)])
    np.savez(run_dir / "truth.npz", trail=np.column_stack([t, np.zeros((len(t), 5))]),
             people=np.stack([walker, stander], axis=1))
    stamps, counts, rows = [], [], []
    for at in np.arange(0.1, 5.0, 0.1):
        seen = speed * (at - lag_s)
        rows += [[1, seen, 2.0, speed, 0.0, 0.25, 1, 0, 10, at] + [0.0] * 16,      # the walker
                 [2, 3.0, -2.0, 0.0, 0.0, 0.25, 1, 0, 10, at] + [0.0] * 16,        # standing
                 [3, seen + 0.5, 2.0, speed, 0.0, 0.25, 0, 0, 1, 0.0] + [0.0] * 16]  # tentative
        stamps.append(at)
        counts.append(3)
    np.savez(run_dir / "tracks.npz", sim_time=np.array(stamps), counts=np.array(counts),
             rows=np.array(rows, dtype=np.float64), columns=np.array(TRACK_COLUMNS))


def test_a_track_kept_behind_a_walker_reads_as_that_time_and_only_it_counts(tmp_path):
    _records(tmp_path, 0.08)
    lags = track_lags(tmp_path)
    assert len(lags) == int((np.arange(0.1, 5.0, 0.1) >= 0.5).sum())    # one a report, from 0.5 s
    assert lags == pytest.approx(0.08, abs=1e-6)
    summary = track_lag(tmp_path)
    assert summary["median_ms"] == pytest.approx(80.0) and summary["p90_ms"] == pytest.approx(80.0)
    _records(tmp_path, -0.03)         # ahead of them (a filter overshooting a turn): negative
    assert track_lag(tmp_path)["median_ms"] == pytest.approx(-30.0)


def test_a_run_without_records_or_walkers_has_no_lag(tmp_path):
    assert track_lag(tmp_path) is None
    _records(tmp_path, 0.05, speed=0.1)    # nobody walks fast enough to read time off
    assert track_lag(tmp_path) is None
