"""DO-MPPI in the lockstep simulator: free-path speed, yielding to a crossing person, and
degenerate inputs that must not produce NaN or a crash."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from dompi.msgs import Goal, Scan, Track
from dompi.planning import Footprint, Observation
from services.planner.do_mppi import DoMPPI, StandardMPPI
from sim import scenario
from sim.bench.episode import run_episode, stream
from sim.bench.registry import TruthTracks

FREE = {"robot": {"start": [0, 0, 0], "goal": [10, 0]}, "world": {"bounds": [-2, -4, 13, 4]}}


def crossing_at(speed: float) -> dict:
    """crossing_walk, with the person crossing at ``speed``."""
    import yaml

    data = yaml.safe_load(open(scenario.SCENARIO_DIR / "crossing_walk.yaml"))
    data["pedestrians"][0]["speed_mps"] = speed
    return data


def run(data: dict, planner, run_index: int = 0):
    ep = scenario.parse(copy.deepcopy(data), "test.yaml").episode(0, stream(0, run_index, "scenario"))
    return run_episode(ep, planner, TruthTracks(), run_index, 0)


def test_free_path_of_10_m_at_close_to_top_speed():
    r = run(FREE, DoMPPI())
    assert r.success, r.outcome
    cruise = r.trajectory[40:-40, 6]  # commanded v after the start, before the goal
    assert cruise.mean() >= 0.75, f"cruised at {cruise.mean():.3f} m/s, want close to 0.8"
    assert r.time_to_goal_s <= 14.5


def test_do_mppi_yields_to_a_person_crossing_at_1_2_mps_where_mppi_does_worse():
    data = crossing_at(1.2)
    do, std = [], []
    for i in range(4):
        do.append(run(data, DoMPPI(), i))
        std.append(run(data, StandardMPPI(), i))
    do_hits = sum(r.collision for r in do)
    std_hits = sum(r.collision for r in std)
    summary = [(r.outcome, round(r.min_ped_gap_m, 2)) for r in do + std]
    assert do_hits == 0, f"DO-MPPI collided: {summary}"
    assert std_hits > do_hits, f"standard MPPI should do worse here: {summary}"
    assert all(r.success for r in do), summary
    # Where DO-MPPI changed course for the person, it did so within its 1.5 s horizon of them
    # stepping out; an episode where the robot was past before they arrived needs no response.
    responded = [r.response_time_s for r in do if r.response_time_s is not None]
    assert len(responded) >= 2 and max(responded) <= 1.5, [r.response_time_s for r in do]


def observation(**kw) -> Observation:
    base = dict(t=1.0, pose=np.array([0.0, 0.0, 0.0]), velocity=np.array([0.0, 0.0]),
                goal=Goal(x=5.0, y=0.0), path=np.zeros((0, 3)), footprint=Footprint())
    base.update(kw)
    return Observation(**base)


def finite(cmd) -> bool:
    return math.isfinite(cmd.v) and math.isfinite(cmd.w)


@pytest.fixture
def planner():
    p = DoMPPI(background_noise=False)
    p.reset(np.random.default_rng(0))
    return p


def test_an_obstacle_on_the_robot_gives_a_finite_command(planner):
    on_me = Track(id=1, x=0.0, y=0.0, vx=0.0, vy=0.0, radius=0.3, confirmed=True,
                  covariance=np.eye(4))
    for _ in range(3):
        cmd = planner.plan(observation(tracks=[on_me]))
        assert finite(cmd) and abs(cmd.v) <= 0.8


def test_empty_path_and_no_map_fall_back_to_a_straight_line(planner):
    cmd = planner.plan(observation())
    assert finite(cmd)
    path = planner.path
    assert np.allclose(path[0, :2], [0, 0]) and np.allclose(path[-1, :2], [5, 0])


def test_goal_at_the_robot_is_reached_with_a_zero_command(planner):
    cmd = planner.plan(observation(goal=Goal(x=0.0, y=0.0)))
    assert (cmd.v, cmd.w) == (0.0, 0.0) and cmd.info["status"] == "goal reached"


def test_all_samples_colliding_stop_and_say_so(planner):
    ring = np.full(720, 0.2, np.float32)  # walls 0.2 m away all round: inside the footprint
    scan = Scan(stamp=1.0, angle_min=-math.pi, angle_increment=2 * math.pi / 720, ranges=ring)
    cmd = planner.plan(observation(scan=scan, scan_pose=np.zeros(3)))
    assert (cmd.v, cmd.w) == (0.0, 0.0)
    assert cmd.info["status"] == "all samples collide"


def test_the_reference_path_is_planned_once_per_goal_not_per_cycle(planner):
    planner.plan(observation())
    window = planner.path
    for t in range(3):
        planner.plan(observation(t=1.0 + 0.05 * t, path=np.zeros((0, 3))))  # a fresh empty array
    assert planner.path is window
    planner.plan(observation(goal=Goal(x=3.0, y=1.0)))
    assert planner.path is not window, "a new goal gets a new path"


def drive(planner, pose, goal, seconds, dt=0.05):
    """Closed loop on a unicycle: the planner's commands integrated for ``seconds``."""
    pose, v = np.array(pose, float), np.zeros(2)
    for k in range(int(seconds / dt)):
        cmd = planner.plan(observation(t=1.0 + k * dt, pose=pose.copy(), velocity=v.copy(), goal=goal))
        if cmd.info["status"] == "goal reached":
            return pose, True
        v = np.array([cmd.v, cmd.w])
        pose += [cmd.v * math.cos(pose[2]) * dt, cmd.v * math.sin(pose[2]) * dt, cmd.w * dt]
    return pose, False


def test_a_robot_carried_past_the_goal_turns_back_to_it(planner):
    """Swerving round a person can carry the robot past the goal, off the end of its own path
    and out of the goal critics' range; it must plan again from there and come back."""
    goal = Goal(x=5.0, y=0.0, tolerance=0.25)
    planner.plan(observation(goal=goal))                     # the line from (0, 0) to the goal
    pose, reached = drive(planner, (6.6, 0.9, 0.0), goal, 20.0)
    assert reached, f"still at {pose.round(2)} after 20 s"
    assert np.allclose(planner.path[-1, :2], [5.0, 0.0])


def test_every_status_a_planner_says_is_one_of_the_interfaces_statuses(planner):
    """Statuses are the interface's (dompi.planning.Status), and readers take them apart with
    Status.of: a new status text a reader cannot name fails here."""
    from dompi.planning import Status

    said = [planner.plan(observation(goal=Goal(x=0.0, y=0.0))).info["status"],
            planner.plan(observation()).info["status"]]
    ring = np.full(720, 0.2, np.float32)
    scan = Scan(stamp=2.0, angle_min=-math.pi, angle_increment=2 * math.pi / 720, ranges=ring)
    said.append(planner.plan(observation(t=2.0, scan=scan, scan_pose=np.zeros(3))).info["status"])
    assert [Status.of(s) for s in said] == [Status.GOAL_REACHED, Status.OK, Status.ALL_SAMPLES_COLLIDE]
    assert Status.of(Status.BLOCKED.says("no progress for 10 s")) is Status.BLOCKED
    assert Status.of("idle: no goal") is Status.IDLE and Status.of("okay") is None
    assert Status.of("goal reached") is Status.GOAL_REACHED and Status.of("goal refused: x") is Status.GOAL_REFUSED
