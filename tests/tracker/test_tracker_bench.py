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


def test_on_the_live_scan_path_without_a_map_two_people_passing_keep_their_ids():
    """The same claim on the scans the live tracker gets (swept, binned twice, de-skewed), with
    no map, as live."""
    a = aggregate([run_episode("two_passing", i, 0, scans="live", known_map=False) for i in range(3)])
    assert a["id_switches"] == 0
    assert a["velocity_rmse_1_0s_mps"] < 0.1


def test_on_the_live_scan_path_five_abreast_are_confirmed_while_there_is_time_to_pass_them():
    """Dev group 74 as it ran live (five abreast 0.19 m apart, 1.3 m/s, head-on; the robot on its
    live trail, which turned): on the live scan path without a map every walker is confirmed
    within 0.3 s of first sight. With two missing beams tolerated inside a segment the middle
    ones took up to 2.6 s (0.2-2.6 s), and with the gaps between them also filled from each side
    (before f71f195) 0.5-2.9 s; live the robot was caught planning past a free middle."""
    from pathlib import Path

    run_dir = Path(__file__).parent.parent / "data" / "live_run_dev_group74_f92f4fa"
    e = run_episode("encounter:group", 74, 0, scans="live", known_map=False, follow_dir=run_dir)
    waits = e["time_to_confirm_s"]
    assert len(waits) == 5, waits
    assert max(waits) < 1.0, waits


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


def _live_scan(people, turn_rps=0.0, walls=None, seconds=0.5):
    """The last of the scans LiveScans makes of a robot at the origin turning in place for
    ``seconds`` (20 steps a second, as the bench steps), the people standing where given."""
    import numpy as np

    from sim.bench.live_scans import LiveScans
    from sim.lidar import LidarParams
    from sim.world import StaticWorld

    static = StaticWorld(walls or [], [], (-10.0, -10.0, 10.0, 10.0))
    live = LiveScans(static, LidarParams(), np.random.default_rng(3))
    out = []
    for k in range(int(seconds / 0.05) + 1):
        t = 0.05 * k
        live.record(t, (0.0, 0.0, turn_rps * t), people)
        if k % 2 == 0:
            out += live.take(t)
    return out[-1]


def test_live_scans_keep_five_people_abreast_8_m_out_apart_while_turning():
    """Five abreast at 0.71 m (0.19 m between bodies) 8 m ahead: the live tracker took them for one
    long segment (a wall) while the scan path filled the gaps between them."""
    import numpy as np

    from services.tracker.tracker import Tracker

    people = np.array([[8.0, 0.71 * k, 0.26] for k in (-2, -1, 0, 1, 2)])
    for turn in (0.0, 0.5, -0.8):
        scan, pose, times, seen = _live_scan(people, turn)
        assert sorted(seen) == [0, 1, 2, 3, 4]
        found = Tracker().detect(scan, pose)
        at = sorted(round(c.y, 2) for c in found)
        assert len(found) == 5, f"turning at {turn} rad/s: bodies at y {at}"
        assert np.allclose(at, people[:, 1], atol=0.15), at


def test_live_scans_of_a_robot_standing_still_match_the_instant_scan():
    import math

    import numpy as np

    from sim.lidar import cast_rays
    from sim.world import Box, StaticWorld

    room = [Box(0.0, 3.2, 8.0, 0.2, 0.0), Box(0.0, -3.2, 8.0, 0.2, 0.0),
            Box(4.1, 0.0, 0.2, 6.6, 0.0), Box(-4.1, 0.0, 0.2, 6.6, 0.0)]
    scan, pose, times, seen = _live_scan(np.zeros((0, 3)), walls=room)
    static = StaticWorld(room, [], (-10.0, -10.0, 10.0, 10.0))
    truth, _ = cast_rays(0.0, 0.0, -math.pi + np.arange(800) * 2 * math.pi / 800,
                         static.segments.reshape(-1, 4), static.circle_array, np.zeros((0, 3)))
    ok = np.isfinite(scan.ranges)
    assert ok.mean() > 0.97                                 # 1 % dropouts, nothing else lost
    err = np.abs(scan.ranges[ok] - truth[ok])
    assert np.median(err / truth[ok]) < 0.01 and err.max() < 0.25    # σ 1 % of range, and a beam's width
    assert tuple(pose) == (0.0, 0.0, 0.0) and len(seen) == 0
    assert times.max() <= scan.stamp + 1e-9 and 0.09 < times.max() - times.min() < 0.11


def test_bench_tracker_cli_names_what_a_followed_run_directory_lacks():
    from pathlib import Path

    run_dir = str(Path(__file__).parent.parent / "data" / "live_run_dev_group74_f92f4fa")
    for argv, says in ((["--follow", run_dir], "give --scenario, --split (or --seed) and --first-run"),
                       ([], "give --scenario, or --follow")):
        proc = subprocess.run([sys.executable, "-m", "dompi", "bench", "tracker", *argv],
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode == 2 and says in proc.stderr, proc.stderr

