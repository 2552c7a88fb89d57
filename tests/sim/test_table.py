"""The --quick table on one scenario: complete JSON, metrics within their physical ranges."""

from __future__ import annotations

import json
import subprocess
import sys


def test_quick_table_on_one_scenario(tmp_path):
    out = tmp_path / "table"
    proc = subprocess.run(
        [sys.executable, "-m", "dompi", "bench", "table", "--quick", "--scenario", "crossing_walk",
         "--out", str(out), "--no-progress"], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.with_suffix(".json").read_text())
    planners = {r["planner"] for r in doc["aggregate"]}
    assert planners == {"do_mppi", "mppi", "dwa", "mpc"}
    assert len(doc["episodes"]) == 4 * 10
    for r in doc["aggregate"]:
        assert r["runs"] == 10
        assert 0 <= r["success_pct"] <= 100 and 0 <= r["collision_pct"] <= 100
        assert r["success_pct"] + r["collision_pct"] <= 100 + 1e-9
        assert r["ate_m"] is not None and 0 <= r["ate_m"] < 2.0
        assert r["min_ped_gap_m_mean"] is not None and -0.5 < r["min_ped_gap_m_mean"] < 5.0
        assert r["response_time_s_mean"] is None or 0 <= r["response_time_s_mean"] <= 10.0
        assert r["timing"]["planner_ms_mean"] > 0
    for e in doc["episodes"]:
        assert e["outcome"] in ("success", "collision", "timeout")
        assert e["success"] == (e["outcome"] == "success")
        assert e["path_length_m"] >= 0 and e["sim_time_s"] <= 35.0 + 1e-6
    md = out.with_suffix(".md").read_text()
    assert "Beside the paper" in md and "| crossing_walk | dwa |" in md
    assert out.with_suffix(".png").stat().st_size > 10_000
