"""The lockstep harness: determinism, the counterfactual response time, the CLI."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from dompi.planning import Command
from services.planner.baselines.pure_pursuit import PurePursuit
from sim import scenario
from sim.bench.batch import PER_STEP, aggregate, run_batch, to_json
from sim.bench.episode import run_episode, stream
from sim.bench.registry import TruthTracks

LIDAR_PERIOD_S = 0.1


class BrakeOnSight(PurePursuit):
    """Follows the path, and stops dead `delay_s` after the first track appears."""

    name = "brake_on_sight"

    def __init__(self, delay_s: float = 0.0):
        super().__init__()
        self.delay_s = delay_s
        self.seen_at = None

    def plan(self, obs):
        if obs.tracks and self.seen_at is None:
            self.seen_at = obs.t
        if self.seen_at is not None and obs.t - self.seen_at >= self.delay_s - 1e-9:
            return Command(0.0, 0.0)
        return super().plan(obs)


def episode(name: str, run: int = 0, seed: int = 0):
    return scenario.load(name).episode(seed, stream(seed, run, "scenario"))


@pytest.mark.parametrize("name", ["crossing_walk", "crossing_fast", "same_direction_slow"])
def test_a_controller_that_brakes_on_sight_responds_within_one_lidar_period(name):
    r = run_episode(episode(name), BrakeOnSight(), TruthTracks(), 0, 0)
    assert r.first_sight_s is not None, "the pedestrians were never seen"
    assert r.response_time_s is not None
    assert r.response_time_s <= LIDAR_PERIOD_S + 1e-9


def test_a_late_reaction_is_measured_as_late():
    r = run_episode(episode("crossing_walk"), BrakeOnSight(delay_s=0.5), TruthTracks(), 0, 0)
    assert math.isclose(r.response_time_s, 0.5, abs_tol=0.05 + 1e-9), r.response_time_s


def test_a_planner_that_ignores_people_never_responds_and_collides():
    r = run_episode(episode("crossing_fast"), PurePursuit(), TruthTracks(), 0, 0)
    assert r.response_time_s is None
    assert r.collision and r.collided_with.startswith("pedestrian")
    assert r.min_ped_gap_m < 0


def test_metrics_are_physical_on_a_successful_run():
    r = run_episode(episode("static"), PurePursuit(), TruthTracks(), 0, 0)
    assert r.success and not r.collision
    assert 10.0 / 0.8 < r.time_to_goal_s < 20.0
    assert r.path_length_m >= 9.75  # at least start to goal, less the tolerance
    assert 0.0 <= r.ate_m < 0.1
    assert 0.0 < r.min_static_clearance_m < 1.0
    assert r.min_ped_gap_m is None and r.response_time_s is None
    assert 0.0 < r.timing.harness_fraction <= 1.0


def strip_timing(doc):
    if isinstance(doc, dict):
        return {k: strip_timing(v) for k, v in doc.items() if k != "timing"}
    if isinstance(doc, list):
        return [strip_timing(v) for v in doc]
    return doc


def test_same_seed_same_numbers_whatever_the_workers():
    args = dict(scenarios=["crossing_walk", "same_direction_slow"], planners=["pure_pursuit"],
                runs=3, seed=11, progress=False)
    one = run_batch(workers=1, **args)
    two = run_batch(workers=2, **args)
    a = strip_timing(json.loads(to_json(one, aggregate(one), {})))
    b = strip_timing(json.loads(to_json(two, aggregate(two), {})))
    assert a == b
    other = run_batch(workers=1, **{**args, "seed": 12})
    c = strip_timing(json.loads(to_json(other, aggregate(other), {})))
    assert c != a, "a different seed must give different episodes"


def test_a_batch_without_the_map_runs_its_episodes_as_the_live_bench_does(monkeypatch):
    # known_map False reaches every episode: each is the one run_episode gives without the map,
    # its tracker made without it too, and on an L-shaped route (eval overtaken 5) it is not the
    # one with the map, whose route turns where the goal-only straight line does not
    import sim.bench.batch as B
    from sim.bench.batch import _config, _safety_params, scenario_episode
    from sim.bench.registry import make_tracks

    made = []
    monkeypatch.setattr(B, "make_tracks", lambda name, known_map=True: made.append(known_map)
                        or make_tracks(name, known_map))

    name, seed, run = "encounter:overtaken", 1_000_000, 5
    assert scenario_episode(name, seed, run).meta["turn"], "the drawing must turn for this to tell"
    args = dict(scenarios=[name], planners=["pure_pursuit"], runs=1, seed=seed, workers=1,
                tracks="tracker", progress=False, safety=True, first_run=run)
    without = run_batch(known_map=False, **args)[0]
    assert made[-1] is False, "the episode's tracker was given the map"
    with_map = run_batch(**args)[0]
    assert made[-1] is True
    assert (without.known_map, with_map.known_map) == (False, True)
    direct = run_episode(scenario_episode(name, seed, run), PurePursuit(), make_tracks("tracker", False),
                         run, seed, _config(), safety=_safety_params(), known_map=False)
    assert without.outcome == direct.outcome
    np.testing.assert_array_equal(without.trajectory, direct.trajectory)
    assert without.trajectory.shape != with_map.trajectory.shape or \
        not np.array_equal(without.trajectory, with_map.trajectory)


def test_a_later_first_run_draws_the_same_episodes_as_counting_up_to_them():
    args = dict(scenarios=["crossing_walk"], planners=["pure_pursuit"], seed=11, workers=1,
                progress=False)
    all_three = run_batch(runs=3, **args)
    last_two = run_batch(runs=2, first_run=1, **args)
    assert [e.run for e in last_two] == [1, 2]
    assert last_two[0].trajectory is not None and last_two[1].trajectory is None   # the first kept

    def scored(e):
        return strip_timing(json.loads(json.dumps(e.to_dict(skip=PER_STEP), default=str)))

    assert [scored(e) for e in last_two] == [scored(e) for e in all_three[1:]]
    assert scored(all_three[0]) != scored(all_three[1]), "runs must differ for this to tell"


def test_bench_scenarios_cli_writes_table_json_and_plots(tmp_path):
    out, plot = tmp_path / "r.json", tmp_path / "fig.png"
    proc = subprocess.run(
        [sys.executable, "-m", "dompi", "bench", "scenarios", "--scenario", "crossing_walk", "static",
         "--planner", "pure_pursuit", "--runs", "3", "--json", str(out), "--plot", str(plot),
         "--no-progress"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "### crossing_walk" in proc.stdout and "| pure_pursuit | 3 |" in proc.stdout
    doc = json.loads(out.read_text())
    assert len(doc["episodes"]) == 6 and len(doc["aggregate"]) == 2
    for row in doc["aggregate"]:
        assert 0 <= row["success_pct"] <= 100 and 0 <= row["collision_pct"] <= 100
        assert row["success_pct"] + row["collision_pct"] <= 100
    assert plot.stat().st_size > 10_000
    assert (tmp_path / "fig_trajectories.png").stat().st_size > 10_000


def test_bench_scenarios_plots_a_scenario_file_outside_the_scenario_folder(tmp_path):
    """--plot used to fail with "no scenario" for a file given by path: it looked the name up."""
    own = tmp_path / "my_hall.yaml"
    own.write_text("name: my hall\nrobot: {start: [0, 0], goal: [4, 0]}\n"
                   "world: {bounds: [-1, -2, 6, 2]}\n"
                   "pedestrians: [{start: [3, 1.5], heading_rad: -1.57, speed_mps: 0.5}]\n")
    plot = tmp_path / "fig.png"
    proc = subprocess.run(
        [sys.executable, "-m", "dompi", "bench", "scenarios", "--scenario", str(own),
         "--planner", "pure_pursuit", "--runs", "1", "--plot", str(plot), "--tracks", "none",
         "--safety", "off", "--no-progress"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "fig_trajectories.png").stat().st_size > 10_000


def test_bench_encounters_cli_writes_table_json_and_the_worst_runs(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "dompi", "bench", "encounters", "--family", "crossing", "standing",
         "--runs", "1", "--split", "dev", "--planner", "pure_pursuit", "--tracks", "none",
         "--safety", "off", "--out", str(tmp_path / "enc"), "--no-progress"],
        capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "| crossing | 1 |" in proc.stdout and "dev split (batch seed 0)" in proc.stdout
    doc = json.loads((tmp_path / "enc.json").read_text())
    assert doc["command"]["split"] == "dev" and len(doc["episodes"]) == 2
    assert {r["family"] for r in doc["aggregate"]} == {"crossing", "standing"}
    assert (tmp_path / "enc_crossing.png").stat().st_size > 10_000
    bad = subprocess.run([sys.executable, "-m", "dompi", "bench", "encounters", "--family", "head_in"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "head_on" in bad.stderr


def test_bench_scenarios_cli_names_a_bad_scenario_field(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: {start: [0, 0], goal: [3, 0]}\npedestrians: [{start: [1, 1], heading_rad: 0, speed_mps: fast}]\n")
    proc = subprocess.run(
        [sys.executable, "-m", "dompi", "bench", "scenarios", "--scenario", str(bad),
         "--planner", "pure_pursuit", "--runs", "1", "--no-progress"],
        capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "bad.yaml: pedestrians[0].speed_mps: must be a number" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_a_planner_that_crashes_is_an_error_episode_not_a_lost_batch(monkeypatch, capsys):
    import sim.bench.batch as batch

    class Crashing(PurePursuit):
        def plan(self, obs):
            raise ZeroDivisionError("planner bug")

    monkeypatch.setattr(batch, "make_planner", lambda name: Crashing())
    episodes = run_batch(["static"], ["pure_pursuit"], 2, 0, workers=1, progress=False)
    assert [e.outcome for e in episodes] == ["error", "error"]
    assert "ZeroDivisionError: planner bug" in episodes[0].error
    assert aggregate(episodes)[0]["errors"] == 2
    assert "ERROR in static / pure_pursuit run 0" in capsys.readouterr().err


def test_planner_variants_carry_their_overrides_and_unknown_names_are_refused():
    from dompi.errors import UserError
    from sim.bench.registry import make_planner

    p = make_planner("do_mppi_long_plus")
    assert p.name == "do_mppi_long_plus" and p.dynamic
    assert (p.params.optimizer.samples, p.params.optimizer.steps) == (1200, 50)
    assert p.params.dynamic_obstacles.safety_band_m == 1.0 and p.params.dynamic_obstacles.covariance_growth
    assert make_planner("do_mppi").params.optimizer.steps == 30, "the default is the paper's form"
    assert not make_planner("mppi").dynamic
    with pytest.raises(UserError, match="unknown planner 'dwb'.*do_mppi_long"):
        make_planner("dwb")


def test_the_live_bench_reports_the_hosts_busy_and_stolen_cpu_as_shares_of_the_episode():
    from collections import namedtuple

    from sim.bench.live import _host_cpu

    T = namedtuple("T", "user system idle iowait steal")
    before, after = T(100, 20, 500, 5, 10), T(130, 30, 550, 5, 30)   # 30+10+50+0+20 = 110 s
    host = _host_cpu(before, after)
    assert host == {"busy_pct": round(100 * 60 / 110, 1), "steal_pct": round(100 * 20 / 110, 1)}
    assert _host_cpu(before, before) == {"busy_pct": None, "steal_pct": None}
    # guest time is already inside user (Linux): counting it again would shrink every share
    G = namedtuple("G", "user system idle iowait steal guest")
    host = _host_cpu(G(100, 20, 500, 5, 10, 50), G(130, 30, 550, 5, 30, 70))
    assert host == {"busy_pct": round(100 * 60 / 110, 1), "steal_pct": round(100 * 20 / 110, 1)}
