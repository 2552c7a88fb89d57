"""do_mppi_yield's parts on constructed scenes: the contact cost, speed-scaled radii, the escape
samples and the lane shift."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dompi.msgs import Track
from services.planner.lane import LaneShift
from services.planner.mppi.critics.dynamic_obstacles import DynamicObstaclesCritic, DynamicObstaclesParams
from services.planner.mppi.critics.dynamic_obstacles import growth, predict
from services.planner.mppi.optimizer import Optimizer
from services.planner.params import LaneParams
from services.planner.reference_path import straight_line

from helpers import critic_data, params

T, DT = 50, 0.05


def rollout(speed: float, T: int = T) -> tuple[np.ndarray, np.ndarray]:
    """A straight rollout along +x at ``speed``, and its controls."""
    t = np.arange(1, T + 1) * DT
    traj = np.stack([speed * t, np.zeros(T), np.zeros(T)], -1)
    controls = np.zeros((T, 2))
    controls[:, 0] = speed
    return traj, controls


def walker_towards(x0: float, speed: float = 1.2) -> tuple[np.ndarray, np.ndarray]:
    """A person walking down −x from x0 along the robot's line: centres M×T×2 and radii."""
    t = np.arange(1, T + 1) * DT
    centres = np.stack([x0 - speed * t, np.zeros(T)], -1)[None]
    return centres.astype(np.float32), np.full((1, T), 0.4, np.float32)


def score(p, speeds, obstacles, radii, grow=None, tau=None):
    trajs, ctrls = zip(*(rollout(v) for v in speeds))
    data = critic_data(np.array(trajs), np.array(ctrls), obstacles=obstacles, radii=radii)
    data.obstacle_growth, data.obstacle_tau = grow, tau
    DynamicObstaclesCritic(p, collision_cost=100000.0).score(data)
    return data.costs


def test_counting_steps_inside_prefers_rushing_through_counting_from_contact_does_not():
    centres, radii = walker_towards(2.0)
    paper = DynamicObstaclesParams()
    stop, back, rush = score(paper, [0.0, -0.1, 0.8], centres, radii)
    assert rush < stop, "the paper's per-step count: driving through them fastest looks best"
    yield_ = DynamicObstaclesParams(collision_until_end=True, contact_speed_steps=20.0)
    stop, back, rush = score(yield_, [0.0, -0.1, 0.8], centres, radii)
    assert back < stop < rush, "from first contact on: backing off best, driving in worst"


def test_the_closing_speed_at_contact_costs_more_the_faster_in():
    still = np.repeat(np.array([[[1.2, 0.0]]], np.float32), T, axis=1)  # someone standing ahead
    radii = np.full((1, T), 0.3, np.float32)
    p = DynamicObstaclesParams(collision_until_end=True, contact_speed_steps=20.0)
    slow, fast = score(p, [0.3, 0.8], still, radii)
    assert fast > slow > 0.0


def test_speed_scaled_growth_lets_a_slow_rollout_pass_a_person_a_fast_one_may_not():
    # someone walking 0.5 m ahead, 0.9 m to the side; once behind the rollout, they grow no more
    # than over its reaction time (stopping would not take it out of their way)
    track = Track(id=1, x=0.5, y=0.9, vx=0.3, vy=0.0, radius=0.25, confirmed=True,
                  covariance=np.diag([0.002, 0.002, 0.04, 0.04]))
    p = DynamicObstaclesParams(covariance_growth=True, max_growth_m=0.5, speed_scaled=True,
                               collision_until_end=True)
    centres, radii = predict([track], (0.0, 0.0), 0.0, T, DT, p)
    grow, tau = growth([track], (0.0, 0.0), 0.0, T, DT, p)
    assert radii[0, -1] > radii[0, 0] + 0.3, "the full growth over the 2.5 s horizon"
    slow, fast = score(p, [0.1, 0.8], centres, radii, grow, tau)
    assert slow < 1000.0, "over its own stopping time the slow rollout stays clear"
    assert fast > 100000.0, "the fast one needs longer to stop: the person may be in its way"
    flat = DynamicObstaclesParams(covariance_growth=True, max_growth_m=0.5, collision_until_end=True)
    slow_flat, _ = score(flat, [0.1, 0.8], centres, radii)
    assert slow_flat > 100000.0, "with the growth over the whole horizon it collides"
    behind = Track(id=1, x=-1.0, y=0.9, vx=0.3, vy=0.0, radius=0.25, confirmed=True,
                   covariance=track.covariance)
    centres, radii = predict([behind], (0.0, 0.0), 0.0, T, DT, p)
    grow, tau = growth([behind], (0.0, 0.0), 0.0, T, DT, p)
    assert score(p, [0.8], centres, radii, grow, tau)[0] < 1000.0, "driving on away from them"


def test_a_standing_track_gets_the_standing_padding_and_no_velocity_growth():
    standing = Track(id=1, x=2.0, y=0.0, vx=0.05, vy=0.0, radius=0.25, confirmed=True,
                     covariance=np.diag([0.001, 0.001, 0.09, 0.09]))
    walking = Track(id=2, x=2.0, y=3.0, vx=1.0, vy=0.0, radius=0.25, confirmed=True,
                    covariance=np.diag([0.001, 0.001, 0.09, 0.09]))
    p = DynamicObstaclesParams(speed_scaled=True, standing_padding_m=0.05, padding_m=0.1)
    grow, _ = growth([standing, walking], (0.0, 0.0), 0.0, T, DT, p)
    assert np.allclose(grow[0], [0.30, 0.001, 0.0]) and np.allclose(grow[1], [0.35, 0.001, 0.09])


def test_the_escape_manoeuvres_are_always_among_the_samples_with_people_near():
    p = params(optimizer={"samples": 64, "steps": T, "escape_samples": True})
    opt = Optimizer(p, dynamic=True)
    esc = opt._escapes()
    assert esc.shape[1:] == (T, 2) and len(esc) < 64
    firsts = {(round(float(e[0, 0]), 3), round(float(e[0, 1]), 3)) for e in esc}
    assert {(0.0, 0.0), (p.limits.v_min_mps, 0.0)} <= firsts
    assert any(e[0, 1] > 0 for e in esc if e[0, 0] > 0) and any(e[0, 1] < 0 for e in esc if e[0, 0] > 0)


def lane(**kw) -> LaneShift:
    return LaneShift(LaneParams(enabled=True, **kw), half_width_m=0.25)


def shift(ls, tracks, pose=(0.0, 0.0)):
    path = straight_line((0.0, 0.0, 0.0), (10.0, 0.0), 0.05)
    free = np.full((200, 400), 5.0, np.float32)   # a hall: room everywhere
    return ls.shift(path[:121], pose, tracks, free, (-2.0, -5.0), 0.05)


def test_without_people_the_path_is_as_given():
    path = straight_line((0.0, 0.0, 0.0), (10.0, 0.0), 0.05)[:121]
    out = shift(lane(), [])
    assert np.allclose(out, path)


def test_a_person_walking_down_the_path_moves_it_to_one_side_a_group_further():
    one = [Track(id=1, x=5.0, y=0.2, vx=-1.0, vy=0.0, radius=0.25, confirmed=True)]
    ls = lane()
    out = shift(ls, one)
    assert abs(ls.offset) >= 0.5 and np.sign(ls.offset) == -1, "away from their side of the path"
    assert abs(out[60, 1]) > 0.5 and abs(out[0, 1]) < 0.05, "ramping in from the robot"
    group = [Track(id=i, x=8.0, y=y, vx=-0.8, vy=0.0, radius=0.25, confirmed=True)
             for i, y in enumerate([-1.8, -0.9, 0.0, 0.9, 1.8])]
    lg = lane()
    shift(lg, group)
    assert abs(lg.offset) >= 2.5, "round the end of a group walking abreast"
    assert lg.last_margin.max() >= 0.0


def test_the_side_the_robot_faces_is_nearer_than_the_one_it_must_turn_round_to():
    # someone walking down the middle of the path: either side is as near. A robot turned
    # towards one (live, it had turned towards a side that was the nearer a moment before) goes
    # that way instead of turning round first; with the heading not counted, both go the same way
    walker = [Track(id=1, x=5.0, y=0.0, vx=-1.0, vy=0.0, radius=0.25, confirmed=True)]
    facing_left, facing_right = lane(turn_rate_rps=1.0), lane(turn_rate_rps=1.0)
    shift(facing_left, walker, pose=(0.0, 0.0, 1.0))
    shift(facing_right, walker, pose=(0.0, 0.0, -1.0))
    assert facing_left.offset >= 0.5 and facing_right.offset <= -0.5
    blind = [lane(turn_rate_rps=0.0), lane(turn_rate_rps=0.0)]
    shift(blind[0], walker, pose=(0.0, 0.0, 1.0))
    shift(blind[1], walker, pose=(0.0, 0.0, -1.0))
    assert blind[0].offset == blind[1].offset and abs(blind[0].offset) >= 0.5


def test_a_group_too_near_to_go_round_gently_is_stepped_round_steeply_and_at_speed():
    # five abreast, 4.8 m wide, 8 m ahead at 1 m/s (the dev split's `group` runs): ramped out
    # at one metre sideways per metre, the path crosses the outer one's line as they arrive;
    # ramped out three times as steeply, and driven at 0.8 m/s, it is round them in time
    group = [Track(id=i, x=8.0, y=y, vx=-1.0, vy=0.0, radius=0.25, confirmed=True)
             for i, y in enumerate([-2.4, -1.2, 0.0, 1.2, 2.4])]
    gentle = lane(steep_slope=0.0)
    shift(gentle, group)
    assert gentle.last_margin.max() < 0.0, "no side free at the usual slope"
    ls = lane()
    out = shift(ls, group)
    assert abs(ls.offset) >= 3.0 and ls.last_margin.max() >= 0.0
    assert abs(out[20, 1]) >= 2.5, "nearly three metres sideways within the first metre"
    assert ls.pace is None, "not slowed down in front of the group"


def test_a_side_behind_a_shelf_row_reached_through_a_gap_in_it_is_no_side():
    # an aisle 2.4 m wide, someone walking down its middle at the robot: no side inside it
    # leaves the full clearance. A path through a cross-aisle beside the robot, on behind the
    # shelves, would (the dev split's `head_on` runs 62, 73, 78 went there, and the path
    # critics never pulled the robot back out): the lane keeps to the aisle
    from scipy.ndimage import distance_transform_edt

    res, origin = 0.05, (-2.0, -5.0)
    faces = np.zeros((200, 400), bool)
    xs = np.arange(400) * res + origin[0]
    for y in (1.2, -1.2):
        faces[int(round((y - origin[1]) / res)), :] = True
    faces[int(round((1.2 - origin[1]) / res)), (xs >= -0.5) & (xs <= 1.5)] = False   # the gap
    distance = (distance_transform_edt(~faces) * res).astype(np.float32)
    path = straight_line((0.0, 0.0, 0.0), (10.0, 0.0), 0.05)[:201]
    towards = [Track(id=1, x=5.0, y=0.0, vx=-1.0, vy=0.0, radius=0.25, confirmed=True)]
    ls = lane()
    ls.shift(path, (0.0, 0.0), towards, distance, origin, res)
    assert abs(ls.offset) < 1.2 - 0.25, "inside the aisle"
    corridor = ls._corridor(path[:121, :2].astype(np.float64), np.array([[0.0, 1.0]] * 121),
                            distance, origin, res)
    beyond = int(np.argmin(np.abs(ls.candidates - 2.0)))
    assert corridor[beyond, 10] and not corridor[beyond, 80], "beside the gap, not past it"


def test_someone_standing_leaves_a_narrow_passage_a_walker_would_not():
    standing = [Track(id=1, x=4.0, y=0.0, vx=0.0, vy=0.0, radius=0.25, confirmed=True)]
    ls = lane()
    shift(ls, standing)
    assert 0.6 <= abs(ls.offset) <= 0.8, "past them with the standing clearance"


def test_someone_who_will_cross_the_path_later_slows_the_robot_a_side_step_does_not():
    # 3.5 m to the side of the path at x = 4, walking across at 1 m/s: at 0.8 m/s the robot
    # would be there when they are; slower, it is not
    crosser = [Track(id=1, x=4.0, y=-3.5, vx=0.0, vy=1.0, radius=0.25, confirmed=True)]
    ls = lane()
    shift(ls, crosser)
    assert ls.offset == 0.0, "no side to choose for someone crossing: wait for them"
    assert ls.pace is not None and ls.pace < 0.8
    along = [Track(id=1, x=5.0, y=0.2, vx=-1.0, vy=0.0, radius=0.25, confirmed=True)]
    la = lane(turn_deg=[])
    shift(la, along)
    assert la.offset != 0.0 and la.pace == 0.8, "the side step leaves them room: full speed"


def test_someone_walking_towards_the_robot_may_turn_across_its_path_so_it_passes_slowly():
    # the same walker, 0.2 m off the path, 5 m ahead: the side step leaves room to them as they
    # walk, not if they turn towards the path (the dev split's `turning` runs): once the robot
    # is on its side, a slower pace; getting there, none (slow, it would be left in a group's
    # way); walking away from the robot, they set none
    towards = [Track(id=1, x=5.0, y=0.2, vx=-1.0, vy=0.0, radius=0.25, confirmed=True)]
    ls = lane()
    shift(ls, towards)
    side = ls.offset
    assert side < -0.5 and ls.pace == 0.8, "on the way to its side: at speed"
    shift(ls, towards, pose=(0.0, side))
    assert ls.offset == pytest.approx(side, abs=0.15) and ls.pace is not None and ls.pace < 0.8
    away = [Track(id=1, x=5.0, y=0.2, vx=1.0, vy=0.0, radius=0.25, confirmed=True)]
    la = lane()
    shift(la, away)
    shift(la, away, pose=(0.0, la.offset))
    assert la.pace == 0.8
    turns = lane()._turns(towards[0], (0.0, 0.0), np.array([1.0, 0.0]))
    assert np.allclose(turns, [(-math.sqrt(0.5), -math.sqrt(0.5)), (0.0, -1.0)], atol=1e-9), \
        "turned towards the path: left of it, they turn to −y"


def test_someone_faster_from_behind_never_slows_the_robot():
    # 1.2 m behind, 0.5 m to the side, at 1.3 m/s: slowing down only lets them reach it sooner
    # (the dev split's `overtaken` runs were walked into at the pace's 0.3 m/s); the same
    # person ahead, walking towards the robot on that line, still sets a pace
    behind = [Track(id=1, x=-1.2, y=0.5, vx=1.3, vy=0.0, radius=0.28, confirmed=True)]
    ls = lane()
    shift(ls, behind)
    assert ls.pace is None
    ahead = [Track(id=1, x=2.5, y=0.5, vx=-1.3, vy=0.0, radius=0.28, confirmed=True)]
    la = lane(max_offset_m=0.0)
    shift(la, ahead)
    assert la.pace is not None and la.pace < 0.8


def test_someone_who_stopped_mid_walk_is_also_predicted_walking_on_and_passed_behind():
    from services.planner.params import ResumeParams
    from services.planner.resume import WalkMemory

    memory = WalkMemory(ResumeParams(enabled=True))
    walking = Track(id=7, x=4.0, y=1.0, vx=0.0, vy=-0.9, radius=0.25, confirmed=True)
    assert memory.update([walking], t=10.0) == [], "walking: their own prediction is enough"
    stopped = Track(id=7, x=4.0, y=0.05, vx=0.0, vy=0.0, radius=0.25, confirmed=True)
    on = memory.update([stopped], t=11.0)
    assert len(on) == 1 and (on[0].x, on[0].y, on[0].vx, on[0].vy) == (4.0, 0.05, 0.0, -0.9)
    assert memory.update([stopped], t=16.5) == [], "stood 6.5 s after walking: standing now"
    never = Track(id=8, x=4.0, y=0.05, vx=0.0, vy=0.0, radius=0.25, confirmed=True)
    assert WalkMemory(ResumeParams(enabled=True)).update([never], t=1.0) == []
    # the lane: alone, someone standing on the path is passed on either side; walking on
    # towards −y, they are passed on the side they came from (+y), behind them
    ls = lane()
    shift(ls, [stopped])
    alone = ls.offset
    lb = lane()
    lb.shift(straight_line((0.0, 0.0, 0.0), (10.0, 0.0), 0.05)[:121], (0.0, 0.0), [stopped],
             np.full((200, 400), 5.0, np.float32), (-2.0, -5.0), 0.05, walking_on=on)
    assert alone != 0.0 and lb.offset > 0.0


def l_route() -> np.ndarray:
    """5 m east, then 6 m south: the path's points every 5 cm with their headings."""
    east = np.stack([np.arange(0.0, 5.0, 0.05), np.zeros(100), np.zeros(100)], -1)
    south = np.stack([np.full(121, 5.0), -np.arange(0.0, 6.01, 0.05), np.full(121, -math.pi / 2)], -1)
    return np.concatenate([east, south]).astype(np.float32)


def test_someone_walking_up_the_route_towards_the_robot_is_predicted_round_its_corner():
    # 4 m down the second leg, 0.2 m to its left, walking up it at 1 m/s: walking straight on
    # they cross the end of the first leg long before the robot gets there, and the robot
    # keeps to its path; following the route round the corner (the dev split's `head_on` run
    # 5), they walk down the first leg 0.2 m to its left, and the robot steps to the right
    walker = [Track(id=1, x=5.2, y=-4.0, vx=0.0, vy=1.0, radius=0.25, confirmed=True)]
    hall = np.full((300, 300), 5.0, np.float32)
    straight_on = lane(follow_lateral_m=0.0)
    straight_on.shift(l_route(), (0.0, 0.0), walker, hall, (-5.0, -8.0), 0.05)
    assert straight_on.offset == 0.0
    ls = lane()
    ls.shift(l_route(), (0.0, 0.0), walker, hall, (-5.0, -8.0), 0.05)
    assert ls.offset <= -0.5
    # their walk, 2 s and 6 s on (the window's middle): still on the second leg, then on the
    # first at their offset
    (px, py), = ls._follow(walker[0], np.array([[2.0, 6.0]]))
    assert ls._offsets[2] == 0.0
    assert (px[0, 0, 2], py[0, 0, 2]) == pytest.approx((5.2, -2.0), abs=0.06)
    assert (px[0, 1, 2], py[0, 1, 2]) == pytest.approx((3.0, 0.2), abs=0.06)
    across = [Track(id=1, x=6.3, y=-4.0, vx=0.0, vy=1.0, radius=0.25, confirmed=True)]
    assert ls._follow(across[0], np.zeros((1, 1))) == [], "1.3 m off the path: not walking it"


def test_a_line_walking_across_the_path_met_even_at_the_slowest_pace_is_waited_for():
    # the dev split's `group` run 16: five people in a line 1.2 m apart, 3.6 m to the right of
    # the path, start walking across it at 1.3 m/s, the first of them just ahead of the robot's
    # front: creeping on at the slowest pace walks into them; with the wait, the pace is 0
    line = [Track(id=i, x=4.0 + 1.23 * i, y=-3.6, vx=-0.1, vy=1.3, radius=0.28, confirmed=True)
            for i in range(5)]
    path = straight_line((3.6, 0.0, 0.0), (14.0, 0.0), 0.05)[:201]
    hall = np.full((300, 400), 5.0, np.float32)

    def paced(people, **kw):
        ls = lane(**kw)
        ls.shift(path, (3.6, 0.0), people, hall, (-2.0, -7.5), 0.05)
        return ls

    creep = paced(line)
    assert creep.offset == 0.0 and creep.pace == 0.3
    assert paced(line, wait_for_crossers=True).pace == 0.0
    # someone walking down the path is passed at a side, not waited for
    along = [Track(id=1, x=8.6, y=0.2, vx=-1.0, vy=0.0, radius=0.25, confirmed=True)]
    la = paced(along, wait_for_crossers=True)
    assert la.offset != 0.0 and la.pace is not None and la.pace > 0.0


def test_a_crosser_is_not_waited_for_where_a_group_would_walk_into_the_robot_waiting():
    # four abreast walking at the robot, someone crossing towards the side it steps to (a dev
    # probe of `mixed`: a group and crossers): waiting for the crosser left the robot standing
    # in the group's way. Not yet on its side, where standing would be met, it waits for no
    # one; once there, the crosser is waited for again
    group = [Track(id=i, x=6.0, y=y, vx=-1.2, vy=0.0, radius=0.27, confirmed=True)
             for i, y in enumerate([-1.2, -0.4, 0.4, 1.2])]
    crosser = [Track(id=9, x=4.0, y=2.5, vx=-0.7, vy=-0.9, radius=0.25, confirmed=True)]
    waits = lane(wait_for_crossers=True, refuge_horizon_s=0.0)
    shift(waits, group + crosser)
    assert waits.offset < -2.0 and waits.pace == 0.0, "the old rule: stand in the group's way"
    ls = lane(wait_for_crossers=True)
    shift(ls, group + crosser)
    assert ls.offset == waits.offset and ls.pace == 0.8, "to its side at the fastest pace"
    shift(ls, group + crosser, pose=(0.0, ls.offset))
    assert ls.pace == 0.0, "on its side, out of the group's way: the crosser is waited for"
    assert not ls._standing_met(0.0, -2.4, group) and ls._standing_met(0.0, 0.0, group)
    # someone standing never makes waiting unsafe: they do not walk into the robot
    standing = [Track(id=1, x=0.3, y=0.0, vx=0.0, vy=0.0, radius=0.25, confirmed=True)]
    assert not ls._standing_met(0.0, 0.0, standing)


def test_a_walker_coming_down_a_corridor_is_made_room_for_at_speed():
    # a corridor 2.0 m wide, someone walking down its middle towards the robot: no side leaves
    # a walker's full clearance. Creeping to the side at the slowest pace met them in the
    # middle (the dev split's `head_on` run 26 reached y = 0.25 of the 0.6 it chose, and
    # squeezed past with 5 cm): the robot gets to the side at speed
    from scipy.ndimage import distance_transform_edt

    res, origin = 0.05, (-2.0, -5.0)
    walls = np.zeros((200, 400), bool)
    for y in (1.0, -1.0):
        walls[int(round((y - origin[1]) / res)), :] = True
    distance = (distance_transform_edt(~walls) * res).astype(np.float32)
    path = straight_line((0.0, 0.0, 0.0), (10.0, 0.0), 0.05)[:121]
    towards = [Track(id=1, x=6.0, y=-0.1, vx=-1.0, vy=0.0, radius=0.25, confirmed=True)]
    ls = lane()
    ls.shift(path, (0.0, 0.0), towards, distance, origin, res)
    assert ls.last_margin.max() < 0.0, "no side with the full clearance"
    side = ls.offset
    assert 0.4 <= side <= 0.65, "the roomier side, as far as the wall allows"
    assert ls.pace is None, "getting to the side: not slowed"
    # someone walking the robot's way in that corridor still sets the pace on the way
    ahead = [Track(id=1, x=2.0, y=-0.1, vx=0.3, vy=0.0, radius=0.25, confirmed=True)]
    la = lane()
    la.shift(path, (0.0, 0.0), ahead, distance, origin, res)
    assert la.last_margin.max() < 0.0 and la.pace is not None and la.pace < 0.8


def test_the_lane_room_to_a_walk_is_the_least_distance_at_every_point_and_time_less_the_need():
    """The lane's kernels keep only the nearest point's length and skip chunks of points too
    far to matter: it must still be the least room over every point and time, a walk that
    changes velocity at its ``from`` (inside a chunk's times or not) included, and a room
    already lower must stay."""
    from services.planner.lane import _room_along_paths, _room_along_walks

    rng = np.random.default_rng(11)
    C, N, J = 7, 30, 5
    offsets = np.linspace(-1.0, 1.0, J)
    for trial in range(200):
        pts = rng.uniform(-3.0, 3.0, (C, N, 2)) if trial % 2 else \
            np.cumsum(rng.uniform(-0.1, 0.2, (C, N, 2)), axis=1)        # scattered, or paths
        times = np.sort(rng.uniform(0.0, 6.0, (C, N)), axis=1) if trial % 3 else rng.uniform(0.0, 6.0, (C, N))
        tau = np.maximum(times[..., None] + offsets, 0.0)
        walks = np.column_stack([rng.uniform(-3, 3, (4, 2)), rng.uniform(-1.5, 1.5, (4, 4)),
                                 [0.0, 1.0, 2.5, 9.0], rng.uniform(0.4, 1.0, 4)])
        start = rng.uniform(-1.0, 3.0, C) if trial % 4 == 0 else np.full(C, np.inf)
        worst = start.copy()
        _room_along_walks(pts, times, offsets, walks, worst)
        want = start.copy()
        for x, y, bvx, bvy, avx, avy, begin, need in walks:
            first, then = np.minimum(tau, begin), np.maximum(tau - begin, 0.0)
            px, py = x + bvx * first + avx * then, y + bvy * first + avy * then
            room = np.hypot(pts[..., 0, None] - px, pts[..., 1, None] - py) - need
            want = np.minimum(want, room.reshape(C, -1).min(axis=1))
        np.testing.assert_allclose(worst, want, rtol=0, atol=1e-12)

    px, py = rng.uniform(-3, 3, (2, 3, C, N, J))
    need = np.array([0.5, 0.7, 0.9])
    worst = np.full(C, 0.2)                 # a room already lower stays
    _room_along_paths(pts, px, py, need, worst)
    room = np.hypot(pts[None, ..., 0, None] - px, pts[None, ..., 1, None] - py) - need[:, None, None, None]
    np.testing.assert_allclose(worst, np.minimum(0.2, room.reshape(3, C, -1).min(axis=(0, 2))), rtol=0, atol=1e-12)


def _costs_by_definition(traj, headings, controls, centres, radii, grow, taus, hl, hw, p, collision):
    """The dynamic critic's cost written out step by step for every person, with no test that
    skips anyone: what the kernel's shortcuts must leave as it is."""
    K, T = traj.shape[:2]
    circ = math.hypot(hl, hw)
    out = np.zeros(K)
    for k in range(K):
        s, contact, deepest = 0.0, False, 0.0
        for t in range(T):
            x, y = traj[k, t, :2]
            c, sn = headings[k, t]
            v = float(controls[k, t, 0])
            scale = max(p.band_min_fraction, min(1.0, abs(v) / p.band_full_speed_mps))
            band = p.safety_band_m * scale
            hit, soft = -1, 0.0
            for m in range(len(centres)):
                dx, dy = centres[m, t, 0] - x, centres[m, t, 1] - y
                lx, ly = c * dx + sn * dy, -sn * dx + c * dy
                tau_e = min(taus[t], p.reaction_s + (abs(v) if v * lx > 0.0 else 0.0) / p.stop_decel_mps2)
                R = grow[m, 0] + min(p.covariance_sigmas * math.sqrt(grow[m, 1] + grow[m, 2] * tau_e ** 2),
                                     p.max_growth_m)
                qx, qy = abs(lx) - hl, abs(ly) - hw
                gap = math.hypot(max(qx, 0.0), max(qy, 0.0)) + min(max(qx, qy), 0.0) - R
                if gap < 0.0:
                    deepest = max(deepest, -gap)
                    hit = m if hit < 0 else hit
                if gap < band:
                    soft = max(soft, (band - gap) / band)
            if hit >= 0:
                if not contact:
                    contact = True
                    dx, dy = centres[hit, t, 0] - x, centres[hit, t, 1] - y
                    closing = max(v * (c * dx + sn * dy) / max(math.hypot(dx, dy), 1e-6), 0.0)
                    s += collision * ((T - t) + p.contact_speed_steps * closing)
            elif not contact:
                s += p.soft_weight * scale * scale * soft / T
        out[k] = s + collision * p.depth_steps * deepest / 0.1
    return out


def test_the_dynamic_critic_skips_only_people_whose_zone_and_band_it_does_not_reach():
    """People all round the samples, many in the box round their reach but beyond its circle
    or a corner's band: every sample's cost is the one written out person by person."""
    p = DynamicObstaclesParams(**{**params().dynamic_obstacles.__dict__, "safety_band_m": 1.0, "covariance_growth": True,
                                  "collision_until_end": True, "contact_speed_steps": 20.0,
                                  "depth_steps": 10.0, "speed_scaled": True})
    rng = np.random.default_rng(4)
    K, T, M = 60, 40, 6
    v = rng.uniform(-0.3, 1.0, (K, 1)) * np.ones((1, T))
    w = rng.uniform(-1.0, 1.0, (K, 1))
    yaw = np.cumsum(w * np.ones((1, T)) * DT, axis=1)
    traj = np.stack([np.cumsum(v * np.cos(yaw) * DT, 1), np.cumsum(v * np.sin(yaw) * DT, 1), yaw], -1)
    controls = np.stack([v, w * np.ones((1, T))], -1)
    at, bearing = rng.uniform(1.2, 3.5, M), rng.uniform(-math.pi, math.pi, M)   # round the robot
    tracks = [Track(id=i, x=float(at[i] * math.cos(bearing[i])), y=float(at[i] * math.sin(bearing[i])),
                    vx=float(-0.5 * math.cos(bearing[i]) + rng.uniform(-0.6, 0.6)),
                    vy=float(-0.5 * math.sin(bearing[i]) + rng.uniform(-0.6, 0.6)) * (i % 3 > 0),
                    radius=0.3, covariance=np.diag(rng.uniform(0.0005, 0.01, 4)), confirmed=True)
              for i in range(M)]
    centres, radii = predict(tracks, (0.0, 0.0), 0.02, T, DT, p)
    grow, tau = growth(tracks, (0.0, 0.0), 0.02, T, DT, p)
    data = critic_data(traj, controls, obstacles=centres, radii=radii)
    data.obstacle_growth, data.obstacle_tau = grow, tau
    DynamicObstaclesCritic(p, collision_cost=100000.0).score(data)
    want = _costs_by_definition(data.trajectories, data.headings, data.controls, data.obstacles,
                                data.obstacle_radii, grow, tau, data.half_length, data.half_width,
                                p, p.weight * 100000.0)
    met = want >= p.weight * 100000.0
    assert met.any() and (~met).any() and (want[~met] > 0).any(), "samples that meet someone, graze a band, or not"
    np.testing.assert_allclose(data.costs, want, rtol=1e-6, atol=1e-9)   # float32 steps in the kernel


def test_the_lane_arc_is_the_length_along_each_candidate_point_by_point():
    from services.planner.lane import _arc

    rng = np.random.default_rng(5)
    pts = np.cumsum(rng.uniform(0.0, 0.1, (4, 25, 2)), axis=1)
    want = np.concatenate([np.zeros((4, 1)), np.cumsum(np.hypot(*np.diff(pts, axis=1).transpose(2, 0, 1)), 1)], 1)
    np.testing.assert_allclose(_arc(pts), want, rtol=0, atol=1e-12)


def test_the_lane_passage_is_the_wall_runs_opened_then_the_free_stretch_round_the_path():
    """Walls are the runs of at least ``run`` points along the path (scipy's binary opening);
    the passage, from the path's offset out each way: past any wall on the path itself (a box it
    runs through), the free stretch up to the next wall."""
    from scipy.ndimage import binary_opening

    from services.planner.lane import _passage

    rng = np.random.default_rng(6)
    for _ in range(200):
        C, N, run = int(rng.integers(3, 15)), int(rng.integers(5, 60)), int(rng.integers(1, 12))
        wall = rng.random((C, N)) < rng.uniform(0.2, 0.95)
        zero = C // 2
        solid = binary_opening(wall, structure=np.ones((1, run), bool)) if run < N else wall
        want = np.zeros_like(wall)
        for n in range(N):
            for rows in (range(zero, C), range(zero, -1, -1)):
                started = False
                for c in rows:
                    if not solid[c, n]:
                        started = want[c, n] = True
                    elif started:
                        break
        np.testing.assert_array_equal(_passage(wall, run if run < N else 1, zero), want)


def test_a_walker_following_the_path_is_placed_where_np_interp_puts_them():
    """The kernel that walks someone back along the path (lane._walk_round) against the numpy
    expression it stands for, on random paths with repeated points, walkers starting before,
    along and past the path, and times that reach beyond either end."""
    from services.planner.lane import _walk_round

    rng = np.random.default_rng(7)
    offsets = np.linspace(-1.0, 1.0, 5)
    for _ in range(200):
        K = int(rng.integers(3, 120))
        steps = rng.uniform(0.0, 0.1, K - 1)
        steps[rng.uniform(size=K - 1) < 0.1] = 0.0                  # repeated points
        s = np.concatenate([[0.0], np.cumsum(steps)])
        xy, normal = rng.normal(0, 5, (K, 2)), rng.normal(0, 1, (K, 2))
        times = rng.uniform(0.0, 6.0, (int(rng.integers(1, 20)), K))
        start, lateral, speed = rng.uniform(-1.0, s[-1] + 1.0), rng.normal(), rng.uniform(0.0, 2.0)
        tx, ty = rng.normal(), rng.normal()
        px, py = _walk_round(s, xy, normal, tx, ty, start, lateral, speed, times, offsets)
        at = start - speed * np.maximum(times[..., None] + offsets, 0.0)
        on, past = np.maximum(at, 0.0), np.minimum(at, 0.0)
        with np.errstate(all="ignore"):
            want_x = np.interp(on, s, xy[:, 0]) + lateral * np.interp(on, s, normal[:, 0]) + past * tx
            want_y = np.interp(on, s, xy[:, 1]) + lateral * np.interp(on, s, normal[:, 1]) + past * ty
        np.testing.assert_array_equal(px, want_x)
        np.testing.assert_array_equal(py, want_y)
