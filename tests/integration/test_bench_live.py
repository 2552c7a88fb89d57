"""`dompi bench live`: whole `dompi up --sim` episodes scored from the ground truth, beside the
lockstep bench on the same drawing. Here one episode of `static` (boxes and a pillar on the way,
no map given to anyone): the live stack drives it to its goal."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.timeout(420)


def test_bench_live_drives_static_to_its_goal_without_a_map_and_puts_lockstep_beside_it(tmp_path):
    out = tmp_path / "live"
    r = subprocess.run([sys.executable, "-m", "dompi", "bench", "live", "--scenario", "static",
                        "--runs", "1", "--split", "dev", "--lockstep", "tracker", "--workers", "1",
                        "--no-progress", "--no-plot", "--out", str(out), "--run-dir", str(tmp_path / "runs")],
                       capture_output=True, text=True, timeout=400)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    doc = json.loads(out.with_suffix(".json").read_text())
    (live,) = doc["live"]
    assert (live["scenario"], live["seed"], live["run"]) == ("static", 0, 0)
    assert live["outcome"] == "success", live
    assert live["collision"] is False and live["path_length_m"] > 9.5
    cycles = live["planner_cycles"]
    assert cycles["cycles"] > 100 and cycles["cycle_max_ms"] > 0
    # the host's CPU over the episode: the stack kept it busy; steal is a share, not a guess
    host = live["host_cpu"]
    assert 0.0 < host["busy_pct"] <= 100.0 and 0.0 <= host["steal_pct"] <= host["busy_pct"]
    (lab,) = doc["lockstep"]
    assert (lab["scenario"], lab["seed"], lab["run"]) == ("static", 0, 0)   # the same drawing
    row = doc["aggregate"][0]
    assert row["live"]["success_pct"] == 100.0 and row["lockstep"]["runs"] == 1
    table = out.with_suffix(".md").read_text()
    assert "| static | **live** | 1 | **100** |" in table and "lockstep (tracker)" in table
    # the live run's own record: its outcome, the ground truth's trail and the tracks as they came
    run_dir = tmp_path / "runs" / "static-0-0"
    assert (run_dir / "truth.npz").exists()
    import numpy as np

    with np.load(run_dir / "tracks.npz") as z:
        t, counts, rows = z["sim_time"], z["counts"], z["rows"]
    assert len(t) > 50 and (np.diff(t) >= 0).all() and counts.sum() == len(rows) > 0
    # replayed in the lockstep simulator to 3 s with the live stack's own tracks, the planner
    # drives the rest of the way to the goal
    r = subprocess.run([sys.executable, "-m", "dompi", "bench", "replay", str(run_dir), "--until", "3",
                        "--tracks", "live", "--out", str(tmp_path / "replay")],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    (row,) = json.loads((tmp_path / "replay.json").read_text())["rows"]
    assert row["outcome"] == "success" and row["robot_at_until"]["x"] > 0.5, row
