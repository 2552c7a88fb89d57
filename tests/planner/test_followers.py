"""Someone keeping the robot's pace behind it is a follower (not run from); someone faster from
behind never is, and a follower who starts closing in is one no longer."""

from __future__ import annotations

from dompi.msgs import Track
from services.planner.followers import FollowerMemory
from services.planner.params import FollowersParams


def walker(x: float, vx: float, y: float = 0.0, id: int = 1) -> Track:
    return Track(id=id, x=x, y=y, vx=vx, vy=0.0, radius=0.25, confirmed=True)


def drive(memory, people, robot_v=0.75, seconds=2.0, dt=0.1, robot_x0=0.0, came_at=None):
    """The robot along +x at robot_v, people walking on at their velocity (having walked at
    ``came_at`` m/s, if given, in the second before); the last answer."""
    out = set()
    if came_at is not None:
        for k in range(-10, 0):
            out = memory.update([walker(p.x, came_at, p.y, p.id) for p in people],
                                (robot_x0, 0.0, 0.0), robot_v, k * dt)
    for k in range(int(round(seconds / dt)) + 1):
        t = k * dt
        now = [walker(p.x + p.vx * t, p.vx, p.y, p.id) for p in people]
        out = memory.update(now, (robot_x0 + robot_v * t, 0.0, 0.0), robot_v, t)
    return out


def test_someone_who_slowed_to_the_robots_pace_behind_it_becomes_a_follower_after_hold_s():
    m = FollowerMemory(FollowersParams(enabled=True, hold_s=1.0))
    pacing = [walker(-1.1, 0.7)]
    assert drive(m, pacing, seconds=0.5, came_at=1.2) == set(), "not before hold_s"
    m.reset()
    assert drive(m, pacing, seconds=1.5, came_at=1.2) == {1}
    # one whose own pace it is walks on when the robot stops: blind walkers at 0.4 m/s behind a
    # robot slowed to theirs walked into it at its goal (same_direction_slow, eval runs 37, 48)
    m.reset()
    assert drive(m, [walker(-1.1, 0.4)], robot_v=0.4, seconds=3.0, came_at=0.4) == set()


def test_someone_who_slowed_long_before_the_gap_held_is_a_follower():
    # the dev split's reactive `overtaken` runs 7 and 49: they came at 1.2 m/s and slowed
    # behind the robot, which sped up and left them behind; four seconds after the slowing they
    # had caught up with its pace and kept it. The fastest must be remembered over the whole
    # memory_s, and the slowing asked of them only when the gap began to hold (the fastest was
    # forgotten before hold_s ended, and they timed out as a walker run from)
    m = FollowerMemory(FollowersParams(enabled=True, hold_s=1.0, memory_s=5.0))
    rx, x, out = 0.0, -1.0, set()
    for k in range(71):
        t = 0.1 * k
        robot_v = 0.4 if t < 0.5 else 0.8
        v = 1.2 if t < 0.5 else (0.4 if t < 4.5 else robot_v - 0.05)
        out = m.update([walker(x, v)], (rx, 0.0, 0.0), robot_v, t)
        if t < 5.45:
            assert out == set(), f"not before hold_s ({t:.1f} s)"
        rx, x = rx + robot_v * 0.1, x + v * 0.1
    assert out == {1}


def test_someone_faster_from_behind_is_never_a_follower():
    # the blind `overtaken` walkers: 1.1 m/s or more, the robot at most 0.8
    m = FollowerMemory(FollowersParams(enabled=True))
    assert drive(m, [walker(-2.5, 1.1)], robot_v=0.8, seconds=1.5) == set()
    # nor is someone slower falling behind: a blind walker at 0.4 m/s behind the robot walked
    # into it when it stopped at its goal (same_direction_slow, eval run 48)
    assert drive(m, [walker(-1.0, 0.4, id=4)], robot_v=0.8, seconds=3.0) == set()
    # nor is anyone ahead, or walking the other way behind
    assert drive(m, [walker(1.5, 0.75, id=2), walker(-1.5, -0.7, id=3)], seconds=3.0) == set()


def test_a_follower_who_closes_in_fast_or_falls_behind_is_one_no_longer():
    p = FollowersParams(enabled=True, hold_s=1.0, release_closing_mps=0.6, range_m=3.0)
    m = FollowerMemory(p)
    assert drive(m, [walker(-1.1, 0.7)], seconds=1.5, came_at=1.2) == {1}
    # the robot slows to 0.4: closing at 0.3 m/s, still a follower (they slow as it does)
    assert m.update([walker(-0.9, 0.7)], (0.0, 0.0, 0.0), 0.4, 1.6) == {1}
    # closing at 0.7 m/s: they are not slowing, run from them again
    assert m.update([walker(-0.8, 0.7)], (0.0, 0.0, 0.0), 0.0, 1.7) == set()
    m2 = FollowerMemory(p)
    assert drive(m2, [walker(-1.1, 0.7)], seconds=1.5, came_at=1.2) == {1}
    assert m2.update([walker(-3.5, 0.7)], (0.0, 0.0, 0.0), 0.75, 1.6) == set(), "out of range"


def test_with_someone_keeping_pace_behind_in_a_corridor_the_robot_stops_at_its_goal():
    # the dev split's reactive `overtaken` run 1: a 2.0 m corridor, someone faster from behind
    # who, steering round the robot (social force), keeps its pace 1.1 m behind instead of
    # passing. Run from as a walker who would not slow, they drove the robot 1.6 m past its
    # goal; then they stood between it and the goal, and the episode timed out
    from sim.bench.batch import _config, _safety_params, scenario_episode
    from sim.bench.episode import run_episode
    from sim.bench.registry import make_planner, make_tracks

    episode = scenario_episode("encounter:overtaken+reactive", 0, 1)
    assert episode.meta["layout"] == "corridor" and episode.meta["people"] == "reactive"
    result = run_episode(episode, make_planner("do_mppi_yield"), make_tracks("tracker"), 1, 0,
                         _config(), safety=_safety_params())
    assert result.success, (result.outcome, result.time_to_goal_s)
    assert result.time_to_goal_s < 1.3 * episode.meta["free_path_s"]
    assert result.path_length_m < episode.meta["length_m"] + 0.5, "not driven past the goal"
