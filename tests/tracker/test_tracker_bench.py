"""The tracker bench on the simulator: the issue's claims that must hold on every run."""

from __future__ import annotations

import json
import subprocess
import sys

from sim.bench.tracker import aggregate, run_episode


def test_two_people_passing_1_m_apart_keep_their_ids():
    a = aggregate([run_episode("two_passing", i, 0) for i in range(3)])
    assert a["id_switches"] == 0
    assert a["velocity_rmse_1_0s_mps"] < 0.1


def test_no_confirmed_tracks_on_walls_in_the_paper_scenarios():
    for name in ("static", "same_direction_slow", "crossing_fast", "crossing_walk"):
        a = aggregate([run_episode(name, i, 0) for i in range(2)])
        assert a["confirmed_on_walls"] == 0, name
        assert a["false_confirmed_per_min"] == 0.0, name


def test_bench_tracker_cli_writes_json(tmp_path):
    out = tmp_path / "t.json"
    proc = subprocess.run([sys.executable, "-m", "dompi", "bench", "tracker", "--scenario",
                           "crossing_walk", "--runs", "2", "--json", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())["results"]["crossing_walk"]
    a = doc["aggregate"]
    assert a["episodes"] == 2 and 0 <= a["position_rmse_m"] < 0.5
    assert a["ms_per_scan_mean"] > 0 and a["time_to_confirm_s_mean"] >= 0.0
    assert "| crossing_walk | 2 |" in proc.stdout
