"""`dompi bench replay`: a recorded run's trail replayed to a time T, then the planner drives."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from dompi.errors import UserError
from sim.bench import replay as R
from sim.bench.batch import _config, _safety_params, scenario_episode
from sim.bench.encounters import default_planner
from sim.bench.episode import run_episode
from sim.bench.registry import make_planner, make_tracks
from sim.encounters import key

SCENARIO, SEED, RUN = key("crossing"), 0, 1      # a dev drawing: someone crosses the route


def _lockstep():
    """The drawing's own lockstep run, with the map, as the replay's reference."""
    p = make_planner(default_planner())
    try:
        return run_episode(scenario_episode(SCENARIO, SEED, RUN), p, make_tracks("tracker"), RUN,
                           SEED, _config(), safety=_safety_params())
    finally:
        p.close()


def _run_dir(tmp_path, trail):
    d = tmp_path / f"{SCENARIO}-{SEED}-{RUN}"
    d.mkdir()
    np.savez(d / "truth.npz", trail=trail, people=np.zeros((len(trail), 0, 5)))
    return d


def test_a_run_replayed_along_its_own_trail_repeats_it_bit_for_bit(tmp_path):
    # the tracker, planner and safety layer saw the same scans while the robot followed the
    # trail, so from T on they decide as they did: the same episode, step for step
    ref = _lockstep()
    assert ref.outcome == "success"
    run_dir = _run_dir(tmp_path, ref.trajectory[:, :6])
    half = float(ref.trajectory[len(ref.trajectory) // 2, 0])
    got = R.replay(run_dir, half, SCENARIO, SEED, RUN, known_map=True)
    assert got.outcome == ref.outcome and got.min_ped_gap_m == ref.min_ped_gap_m
    np.testing.assert_array_equal(got.trajectory, ref.trajectory)


def test_the_robot_follows_the_trail_until_t_and_the_planner_drives_after_it(tmp_path):
    # a trail that stands at the start for 2 s: replayed to 1.5 s the robot stands that long
    # (the planner wanted to go: its commands were not applied), then drives off
    t = np.arange(0.0, 2.0001, 0.05)
    trail = np.zeros((len(t), 6))
    trail[:, 0] = t
    got = R.replay(_run_dir(tmp_path, trail), 1.5, SCENARIO, SEED, RUN, known_map=False)
    tr = got.trajectory
    held = tr[tr[:, 0] <= 1.5 + 1e-9]
    assert (held[:, 1:6] == 0.0).all()
    assert (held[5:, 6] > 0.05).any(), "the planner asked for nothing to be held back from"
    after = tr[tr[:, 0] > 1.5 + 1e-9]
    assert after[:, 1].max() > 1.0


def test_the_trail_is_taken_from_odom_where_the_sim_records_it_into_the_world():
    # odom's origin is the robot's start pose: 1 m ahead of a start at (2, 3) facing +y is (2, 4)
    odom = np.array([[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.5, 0.3, 0.1]])
    world = R.to_world(odom, (2.0, 3.0, math.pi / 2))
    np.testing.assert_allclose(world[:, 1:4], [[2.0, 3.0, math.pi / 2], [2.0, 4.0, math.pi / 2 + 0.5]],
                               atol=1e-12)
    np.testing.assert_array_equal(world[:, [0, 4, 5]], odom[:, [0, 4, 5]])


def test_a_run_dir_without_a_trail_or_a_readable_name_is_refused(tmp_path):
    d = tmp_path / "not-a-run"
    d.mkdir()
    with pytest.raises(UserError, match="truth.npz"):
        R.load_trail(d)
    with pytest.raises(UserError, match="give --scenario"):
        R.drawing(d, None, None, None)
    assert R.drawing(tmp_path / "encounter:mixed-1000000-4", None, None, None) == \
        ("encounter:mixed", 1000000, 4)
    bad = tmp_path / "bad"
    bad.mkdir()
    trail = np.zeros((3, 6))
    trail[:, 0] = [0.0, 0.1, 0.05]
    np.savez(bad / "truth.npz", trail=trail, people=np.zeros((0, 0, 5)))   # as dompi up writes it
    with pytest.raises(UserError, match="back in time"):
        R.load_trail(bad)
    out = subprocess.run([sys.executable, "-m", "dompi", "bench", "replay", str(d), "--until", "1"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode != 0 and "give --scenario" in out.stderr


class _Bus:
    """Stands in for the node: the monitor only registers handlers with it."""

    def watch_liveliness(self, service, on_change):
        pass

    def subscribe(self, topic, msg_type, handler, depth):
        pass


def test_the_live_tracks_dompi_up_keeps_come_back_when_they_arrived_in_the_world_frame(tmp_path):
    from types import SimpleNamespace

    from dompi.launch.monitor import Monitor
    from dompi.launch.up import _save_trail
    from dompi.msgs import Track, Tracks

    m = Monitor(_Bus(), [], (0.6, 0.5))
    cov = np.diag([0.01, 0.04, 0.1, 0.2])
    m.on_tracks(Tracks(tracks=[Track(id=7, x=1.0, y=0.0, vx=1.0, vy=0.0, radius=0.3, confirmed=True,
                                     hits=5, age=1.5, covariance=cov)]))
    (_, rows), = m.seen.tracks
    # the sim's clock ran from 0 to 1 s while the monotonic one went 100 → 101; they came at 100.5
    s = m.seen
    s.trail[:], s.trail_at[:] = [(0.0, 0, 0, 0, 0, 0), (1.0, 0, 0, 0, 0, 0)], [100.0, 101.0]
    s.people[:] = [np.zeros((0, 5))] * 2
    s.tracks.clear()
    s.tracks.append((100.5, rows))
    _save_trail(tmp_path / "truth.npz", s)
    live = R.RecordedTracks(tmp_path, (2.0, 3.0, math.pi / 2))   # odom's origin: the start pose
    assert live.update(None, None, SimpleNamespace(t=0.45)) == []
    (t,) = live.update(None, None, SimpleNamespace(t=0.5))
    assert (t.id, t.confirmed, t.hits) == (7, True, 5)
    np.testing.assert_allclose([t.x, t.y, t.vx, t.vy], [2.0, 4.0, 0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(np.diag(t.covariance), [0.04, 0.01, 0.2, 0.1], atol=1e-12)


def test_without_a_map_the_planner_is_given_the_goal_and_no_route():
    # the route is what a global planner makes on the map: a robot without one (live, and the
    # replay as live) has only the goal, and plans its own straight line round what it sees
    import dataclasses

    from dompi.planning import Command

    class Recorder:
        name = "recorder"

        def __init__(self):
            self.paths, self.maps = [], []

        def reset(self, rng):
            pass

        def plan(self, obs):
            self.paths.append(len(obs.path))
            self.maps.append(obs.static_map is not None)
            return Command(0.0, 0.0)

    episode = dataclasses.replace(scenario_episode(SCENARIO, SEED, RUN), timeout_s=0.3)
    for known_map in (True, False):
        rec = Recorder()
        run_episode(episode, rec, make_tracks("truth"), RUN, SEED, _config(), record=False,
                    known_map=known_map)
        assert rec.paths and set(rec.maps) == {known_map}
        assert set(rec.paths) == ({len(episode.route)} if known_map else {0}), rec.paths
