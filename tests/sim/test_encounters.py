"""The encounter suite: every family draws valid, repeatable episodes that really meet the robot."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sim.bench.batch import run_batch, scenario_episode
from sim.encounters import EVAL_SEED, SPLITS, Family, from_key, key, names, split_of
from sim.world import World
from dompi.errors import UserError
from dompi.planning import Footprint
from sim.pedestrians import Crowd
from sim.robot import DiffDriveRobot, RobotParams


@pytest.mark.parametrize("family", names())
def test_every_family_draws_people_inside_the_world_and_clear_of_the_robot(family):
    for run in range(6):
        ep = scenario_episode(key(family), EVAL_SEED, run)
        xmin, ymin, xmax, ymax = ep.static.bounds
        assert ep.pedestrians, f"{family} run {run}: nobody in it"
        assert xmin <= ep.goal[0] <= xmax and ymin <= ep.goal[1] <= ymax
        world = World(ep.static, DiffDriveRobot(RobotParams(), *ep.start), Crowd(ep.pedestrians),
                      Footprint())
        assert world.static_clearance > 0.2, f"{family} run {run}: the robot starts in a wall"
        assert world.ped_gaps.min() > 0.3, f"{family} run {run}: a person starts on the robot"
        for p in ep.pedestrians:
            x, y = p.waypoints[0]
            assert xmin < x < xmax and ymin < y < ymax, f"{family} run {run}: {p} starts outside"
            assert p.start_delay_s >= 0.0 and p.speed_mps >= 0.0
        assert ep.meta["family"] == family and ep.meta["free_path_s"] > 0


@pytest.mark.parametrize("family", ["head_on", "overtaking", "overtaken"])
def test_people_walking_along_the_route_keep_their_bodies_clear_of_the_walls(family):
    # drawn beside the route in a corridor, a walker whose shoulder ran inside the wall was
    # merged with it in every scan (and erased with it by the map filter)
    for split in ("dev", "eval"):
        for run in range(50):
            ep = scenario_episode(key(family), SPLITS[split], run)
            for p in ep.pedestrians:
                w = p.waypoints
                gap = min(ep.static.clearance(*(a + f * (b - a)), 0.0, Footprint(0.01, 0.01))
                          for a, b in zip(w[:-1], w[1:]) for f in np.linspace(0.0, 1.0, 25))
                gap -= p.radius_m
                assert gap > 0.05, f"{family} {split} run {run}: {gap:.2f} m from a wall"


def test_a_group_never_stands_or_walks_inside_itself_in_the_hall():
    # a line waiting at one start point for its turns, or clipped to the hall's end, stood
    # (and walked) inside one another: the lidar saw one body where the drawing had three
    for split in ("dev", "eval"):
        for run in range(50):
            ep = scenario_episode(key("group"), SPLITS[split], run)
            crowd, rng = Crowd(ep.pedestrians), np.random.default_rng(0)
            inner = ep.meta["width_m"] / 2 - 0.1     # beyond the walls they walk out of sight
            for k in range(int(ep.timeout_s / 0.1)):
                crowd.step(k * 0.1, 0.1, rng)
                seen = np.abs(crowd.pos[:, 1]) < inner
                pos, r = crowd.pos[seen], crowd.radius[seen]
                gap = np.hypot(*(pos[:, None] - pos[None]).transpose(2, 0, 1)) - r[:, None] - r[None]
                gap[np.diag_indices(len(pos))] = np.inf
                assert len(pos) < 2 or gap.min() > 0.0, \
                    f"group {split} run {run} at {k * 0.1:.1f} s: two people {-gap.min():.2f} m inside one another"


def test_episodes_repeat_for_a_seed_and_differ_between_runs_and_families():
    a = scenario_episode(key("crossing"), EVAL_SEED, 3)
    b = scenario_episode(key("crossing"), EVAL_SEED, 3)
    c = scenario_episode(key("crossing"), EVAL_SEED, 4)
    d = scenario_episode(key("head_on"), EVAL_SEED, 3)
    assert np.array_equal(a.pedestrians[0].waypoints, b.pedestrians[0].waypoints)
    assert a.static.bounds == b.static.bounds
    assert not np.array_equal(a.pedestrians[0].waypoints, c.pedestrians[0].waypoints)
    assert a.meta != d.meta or not np.array_equal(a.route, d.route)


def test_the_split_rule_and_the_kinds_of_people():
    assert split_of(0) == "dev" and split_of(EVAL_SEED - 1) == "dev" and split_of(EVAL_SEED) == "eval"
    # eval2 is held out by the same rule, and draws other runs than eval
    assert split_of(SPLITS["eval2"]) == "eval"
    e, e2 = (scenario_episode(key("crossing"), SPLITS[s], 3) for s in ("eval", "eval2"))
    assert not np.array_equal(e.pedestrians[0].waypoints, e2.pedestrians[0].waypoints)
    reactive = from_key(key("head_on", "reactive"))
    assert reactive.people == "reactive" and reactive.family == "head_on"
    ep = reactive.episode(EVAL_SEED, np.random.default_rng(0))
    assert all(p.reactive for p in ep.pedestrians)
    assert not any(p.reactive for p in Family("head_on").episode(EVAL_SEED, np.random.default_rng(0)).pedestrians)
    with pytest.raises(UserError, match="unknown encounter family 'head_in'.*head_on"):
        Family("head_in")
    with pytest.raises(UserError, match="unknown kind of people"):
        Family("head_on", "polite")


PROBES = Path(__file__).resolve().parents[2] / "sim" / "encounters" / "probes"


def test_a_ranges_file_narrows_the_draw_and_leaves_the_rest_of_families_yaml():
    """A dev probe's file replaces only the keys it names: every head_on run in a corridor of
    1.8-2.0 m, the walkers' own ranges as families.yaml draws them."""
    narrow = str(PROBES / "narrow_corridor_head_on.yaml")
    eps = [scenario_episode(key("head_on", ranges=narrow), 0, run) for run in range(12)]
    assert {e.meta["layout"] for e in eps} == {"corridor"}
    assert all(1.8 <= e.meta["width_m"] <= 2.0 and e.meta["ranges"] == narrow for e in eps)
    plain = [scenario_episode(key("head_on"), 0, run).meta for run in range(12)]
    assert {m["layout"] for m in plain} != {"corridor"} and "ranges" not in plain[0]
    lo, hi = 0.6, 1.4                                   # head_on.speed_mps, not in the file
    assert all(lo <= p.speed_mps <= hi for e in eps for p in e.pedestrians)
    again = from_key(key("head_on", ranges=narrow))
    assert again.ranges == narrow and again.family == "head_on" and again.people == "blind"


def test_a_ranges_file_with_a_key_families_yaml_lacks_is_refused_by_name(tmp_path):
    bad = tmp_path / "typo.yaml"
    bad.write_text("families:\n  head_on:\n    speed_mps: [0.5, 0.6]\n    ofset_m: [0, 0]\n")
    with pytest.raises(UserError, match=r"no key families\.head_on\.ofset_m in families.yaml"):
        Family("head_on", ranges=str(bad))
    bad.write_text("layouts: [corridor]\n")
    with pytest.raises(UserError, match="layouts must be a mapping"):
        Family("head_on", ranges=str(bad))
    bad.write_text("- 1\n")
    with pytest.raises(UserError, match="a mapping like families.yaml's"):
        Family("head_on", ranges=str(bad))


def test_the_bench_refuses_a_ranges_file_on_the_eval_split():
    from dompi.cli.main import build_parser
    from sim.bench.encounters import run

    args = build_parser().parse_args(["bench", "encounters", "--family", "head_on", "--ranges",
                                      str(PROBES / "narrow_corridor_head_on.yaml")])
    with pytest.raises(UserError, match="needs --split dev"):
        run(args)


def test_a_robot_that_ignores_people_meets_them_in_the_families_that_cross_its_way():
    """The timing is the suite's point: pure pursuit (no safety layer) must hit them."""
    families = ["crossing", "head_on", "emergence", "group"]
    eps = run_batch([key(f) for f in families], ["pure_pursuit"], 10, EVAL_SEED, workers=1,
                    tracks="none", progress=False)
    for f in families:
        hits = [e.collision for e in eps if e.scenario == f]
        assert sum(hits) >= 8, f"{f}: pure pursuit collided in only {sum(hits)} of 10"


def test_an_aisle_emergence_is_hidden_until_the_robot_is_close():
    """The person waits in a cross-aisle behind the shelf end: first sight comes late."""
    eps = run_batch([key("emergence")], ["pure_pursuit"], 6, EVAL_SEED, workers=1,
                    tracks="none", progress=False)
    late = [e.first_sight_s for e in eps if e.first_sight_s is not None and e.first_sight_s > 1.0]
    assert len(late) >= 5, [e.first_sight_s for e in eps]


def test_the_simulator_runs_a_family_as_the_lockstep_bench_draws_it():
    # `dompi bench live --scenario encounter:head_on` hands the key to the simulator service:
    # it draws the same episode as the lockstep bench, and refuses an unknown family at start
    import dataclasses

    from sim.config import load_config
    from sim.service import describe

    cfg = load_config()
    cfg = dataclasses.replace(cfg, service=dataclasses.replace(cfg.service, scenario="encounter:head_on",
                                                                seed=EVAL_SEED, run=3))
    ep = scenario_episode("encounter:head_on", EVAL_SEED, 3)
    got = describe(cfg)
    assert got["scenario"] == "head_on" and got["people"] == len(ep.pedestrians) == 1
    assert got["timeout_s"] == ep.timeout_s
    bad = dataclasses.replace(cfg, service=dataclasses.replace(cfg.service, scenario="encounter:head_in"))
    with pytest.raises(UserError, match="unknown encounter family"):
        describe(bad)
