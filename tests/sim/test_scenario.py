"""Scenario files: the shipped ones load; errors name the field; draws follow the seed."""

from __future__ import annotations

import numpy as np
import pytest

from sim import scenario
from sim.bench.episode import stream
from sim.scenario import ScenarioError, parse

SHIPPED = ["static", "same_direction_slow", "crossing_fast", "crossing_walk"]

BASE = {"robot": {"start": [0, 0, 0], "goal": [10, 0]},
        "pedestrians": [{"start": [5, -3], "heading_rad": 1.57, "speed_mps": 1.0}]}


def with_change(path: list, value):
    import copy

    data = copy.deepcopy(BASE)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenarios_load_and_draw(name):
    sc = scenario.load(name)
    ep = sc.episode(0, stream(0, 0, "scenario"))
    assert ep.route.shape[1] == 3 and len(ep.route) > 10
    assert ep.timeout_s > 10
    if name != "static":
        assert ep.pedestrians


def test_same_seed_same_episode_and_runs_differ():
    sc = scenario.load("crossing_fast")
    a = sc.episode(0, stream(0, 3, "scenario"))
    b = sc.episode(0, stream(0, 3, "scenario"))
    c = sc.episode(0, stream(0, 4, "scenario"))
    assert [p.speed_mps for p in a.pedestrians] == [p.speed_mps for p in b.pedestrians]
    assert [p.speed_mps for p in a.pedestrians] != [p.speed_mps for p in c.pedestrians]
    for p in a.pedestrians:
        assert 1.2 <= p.speed_mps <= 1.5


@pytest.mark.parametrize("path, value, message", [
    (["pedestrians", 0, "speed_mps"], "fast",
     "x.yaml: pedestrians[0].speed_mps: must be a number, {uniform: [lo, hi]} or {choice: [...]} (got 'fast')"),
    (["pedestrians", 0, "speed_mps"], {"uniform": [2, 1]}, "pedestrians[0].speed_mps: uniform bounds"),
    (["pedestrians", 0, "speed_mps"], -1, "pedestrians[0].speed_mps: must be in [0.0, 5.0]"),
    (["pedestrians", 0, "sped_mps"], 1, "pedestrians[0].sped_mps: is not a known field here"),
    (["robot", "start"], [0], "robot.start: must be a list of 2 or 3 numbers"),
    (["robot", "goal"], None, "robot.goal: must be a list of 2 or 3 numbers"),
    (["pedestrians", 0, "waypoints"], [[1, 1]], "pedestrians[0].heading_rad: give exactly one of"),
    (["world"], {"walls": [{"from": [0, 0]}]}, "world.walls[0].to: is required"),
    (["robot", "goal"], [float("inf"), 0], "robot.goal[0]: must be a finite number (got inf)"),
    (["robot", "goal"], [50.0, 0.0], "robot.goal: (50, 0) is outside the world"),
    (["robot", "start"], [0.0, float("nan")], "robot.start[1]: must be a finite number"),
    (["pedestrians", 0, "start"], [0.0, 40.0], "pedestrians[0].start: (0, 40) is outside the world"),
    (["pedestrians", 0, "speed_mps"], {"uniform": [1.0, float("inf")]},
     "pedestrians[0].speed_mps: must be a finite number"),
])
def test_errors_name_the_field(path, value, message):
    with pytest.raises(ScenarioError) as err:
        parse(with_change(path, value), "x.yaml")
    assert message in str(err.value)


def test_a_misspelt_required_field_is_named_as_the_likely_misspelling():
    data = with_change(["pedestrians", 0, "sped_mps"], 1.0)
    del data["pedestrians"][0]["speed_mps"]
    with pytest.raises(ScenarioError) as err:
        parse(data, "x.yaml")
    assert "pedestrians[0].speed_mps: is required (is 'sped_mps' a misspelling of it?)" in str(err.value)


def test_unknown_scenario_lists_the_known_ones():
    with pytest.raises(ScenarioError, match="one of: crossing_fast, crossing_walk"):
        scenario.load("nope")


def test_any_file_path_is_accepted(tmp_path):
    f = tmp_path / "mine.yaml"
    f.write_text("robot: {start: [0, 0], goal: [3, 0]}\n")
    sc = scenario.load(str(f))
    assert sc.name == "mine"
    ep = sc.episode(0, np.random.default_rng(0))
    assert np.allclose(ep.route[-1, :2], [3, 0])


def test_the_live_sim_and_the_lockstep_bench_draw_the_same_episode_for_a_seed_and_run():
    """`dompi up --seed S --run R` (sim/service.py) and run R of the lockstep bench under batch
    seed S (sim/bench/batch.py) are one drawing, so `dompi bench live` compares like with like."""
    from sim.bench.batch import scenario_episode
    from sim.bench.episode import stream
    from sim.scenario import load

    def people(ep):
        return np.concatenate([np.ravel(p.waypoints) for p in ep.pedestrians] +
                              [[p.speed_mps for p in ep.pedestrians]])

    sc = load("crossing_walk")
    a = scenario_episode("crossing_walk", 7, 3)
    np.testing.assert_array_equal(people(a), people(sc.draw(7, 3)))
    np.testing.assert_array_equal(people(a), people(sc.episode(7, stream(7, 3, "scenario"))))
    assert not np.array_equal(people(a), people(sc.draw(7, 4)))
