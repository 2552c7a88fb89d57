"""Replanning round structure the reference path did not know (services/planner/replan.py)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dompi.msgs import Track
from services.planner.costmap import LocalCostmap
from services.planner.params import load_params
from services.planner.reference_path import straight_line
from services.planner.replan import Replanner, grid_path, grid_toward

P = load_params()
CLEARANCE = 0.25 + P.obstacles.collision_margin_m


def costmap_with(box=None, wall_x=None):
    """A local costmap at the origin with a box (x0, y0, x1, y1) or a wall across at x."""
    cm = LocalCostmap(P.costmap)
    cm._recenter(0.0, 0.0)
    n, res = cm.n, cm.res
    xs = cm.origin[0] + (np.arange(n) + 0.5) * res
    ys = cm.origin[1] + (np.arange(n) + 0.5) * res
    gx, gy = np.meshgrid(xs, ys)
    lethal = np.zeros((n, n), bool)
    if box is not None:
        lethal |= (gx >= box[0]) & (gx <= box[2]) & (gy >= box[1]) & (gy <= box[3])
    if wall_x is not None:
        lethal |= np.abs(gx - wall_x) < 0.05
    cm.marks = lethal.astype(np.uint8)
    from scipy.ndimage import distance_transform_edt
    cm.distance = (distance_transform_edt(~lethal) * res).astype(np.float32)
    return cm


def clearance_along(cm, path):
    c = np.floor((path[:, 0] - cm.origin[0]) / cm.res).astype(int)
    r = np.floor((path[:, 1] - cm.origin[1]) / cm.res).astype(int)
    inside = (r >= 0) & (c >= 0) & (r < cm.n) & (c < cm.n)
    return cm.distance[r[inside], c[inside]]


def test_a_box_on_the_line_gets_a_detour_that_clears_it_and_rejoins_the_line():
    cm = costmap_with(box=(1.5, -0.5, 2.5, 0.5))
    line = straight_line((0.0, 0.0), (10.0, 0.0), 0.05)
    rp = Replanner(P.replan, CLEARANCE, 0.05)
    new = rp.check(0.0, line, 0, (0.0, 0.0, 0.0), cm)
    assert new is not None and rp.blocked is None
    assert clearance_along(cm, new).min() >= CLEARANCE - cm.res    # the detour keeps clear
    assert np.hypot(*(new[0, :2] - [0.0, 0.0])) < 0.1                # from the robot
    assert np.allclose(new[-1, :2], [10.0, 0.0])                      # to the same goal
    # back on the line past it, target_past_m on from where the line clears the box
    far = new[new[:, 0] > 2.5 + CLEARANCE + P.replan.target_margin_m + P.replan.target_past_m + 0.1]
    assert len(far) and np.abs(far[:, 1]).max() < 1e-6
    assert rp.check(0.5, line, 0, (0.0, 0.0, 0.0), cm) is None        # at most once a second
    assert rp.check(2.0, new, 0, (0.0, 0.0, 0.0), cm) is None         # the detour is not blocked


def test_a_box_seen_by_its_near_face_is_rejoined_past_its_depth_and_kept_to_one_side():
    """The scan shows a box's near face only, and behind it looks free: a detour rejoining the
    line just behind the face runs into the box, and once its side is seen the search to a
    point behind the face goes round the side still unseen: the robot turns back. Rejoined
    ``target_past_m`` past the blockage, the detour keeps the side it took."""
    face = (1.5, -0.4, 1.55, 0.6)                       # nearer its lower end: round below
    line = straight_line((0.0, 0.0), (10.0, 0.0), 0.05)
    rp = Replanner(P.replan, CLEARANCE, 0.05)
    first = rp.check(0.0, line, 0, (0.0, 0.0, 0.0), costmap_with(box=face))
    assert first is not None and rp.blocked is None
    off = np.flatnonzero(np.abs(first[:, 1]) > 1e-3)
    rejoin = first[off[-1] + 1, 0]                             # back on the line from here
    assert rejoin >= 1.55 + CLEARANCE + P.replan.target_past_m - 0.1
    # on its way round, below the box, the robot sees its lower side as well
    k = int(np.argmin(np.hypot(first[:, 0] - 1.0, first[:, 1] + 0.7)))
    pose = (float(first[k, 0]), float(first[k, 1]), 0.0)
    seen = costmap_with(box=face)
    more = costmap_with(box=(1.5, -0.45, 2.5, -0.4))
    seen.marks |= more.marks
    seen.distance = np.minimum(seen.distance, more.distance)
    again = rp.check(2.0, first, k, pose, seen)
    path = first[k:] if again is None else again
    over = path[(path[:, 0] > 1.4) & (path[:, 0] < 2.6)]
    assert len(over) and over[:, 1].max() < -0.4               # round the box below, still


def test_a_person_in_the_costmap_is_no_reason_to_replan():
    cm = costmap_with(box=(1.8, -0.3, 2.4, 0.3))
    person = Track(id=1, x=2.1, y=0.0, radius=0.3, covariance=np.eye(4) * 0.01, confirmed=True)
    line = straight_line((0.0, 0.0), (10.0, 0.0), 0.05)
    rp = Replanner(P.replan, CLEARANCE, 0.05)
    assert rp.check(0.0, line, 0, (0.0, 0.0, 0.0), cm, [person]) is None
    assert rp.blocked is None


def test_a_box_the_tracker_follows_as_structure_is_still_gone_round():
    """Without a map the tracker follows a box's corner too; it says the track stands on
    structure, and the box stays in the way (taken out, the path went back through it)."""
    cm = costmap_with(box=(1.5, -0.5, 2.5, 0.5))
    corner = Track(id=1, x=2.0, y=0.0, radius=0.45, covariance=np.eye(4) * 0.01, confirmed=True,
                   structure=True)
    line = straight_line((0.0, 0.0), (10.0, 0.0), 0.05)
    rp = Replanner(P.replan, CLEARANCE, 0.05)
    new = rp.check(0.0, line, 0, (0.0, 0.0, 0.0), cm, [corner])
    assert new is not None and rp.blocked is None
    assert clearance_along(cm, new).min() >= CLEARANCE - cm.res
    person = dataclasses.replace(corner, structure=False)       # a person there: no new path
    assert Replanner(P.replan, CLEARANCE, 0.05).check(0.0, line, 0, (0.0, 0.0, 0.0), cm, [person]) is None


def test_a_path_the_lane_already_takes_round_the_structure_is_not_planned_again():
    """Without a map someone standing in a corridor is structure to the tracker. The lane takes
    the robot to one side of them; a detour searched from the middle may take the other side and
    pulls the robot back across. Where the path the robot follows keeps clear, none is made; where
    it does not, a detour is made as before."""
    cm = costmap_with(box=(2.9, -0.2, 3.2, 0.2))                     # someone's near side
    standing = Track(id=1, x=3.15, y=0.0, radius=0.25, covariance=np.eye(4) * 0.01,
                     confirmed=True, structure=True)
    line = straight_line((0.0, 0.0), (10.0, 0.0), 0.05)
    side = line.copy()
    side[:, 1] = 0.7                                                 # the lane's side, 0.5 m clear
    rp = Replanner(P.replan, CLEARANCE, 0.05)
    assert rp.check(0.0, line, 0, (0.0, 0.7, 0.0), cm, [standing], followed=side) is None
    assert rp.blocked is None
    through = line.copy()
    through[:, 1] = 0.3                                              # a side too near them
    assert Replanner(P.replan, CLEARANCE, 0.05).check(0.0, line, 0, (0.0, 0.3, 0.0), cm, [standing],
                                                      followed=through) is not None
    assert Replanner(P.replan, CLEARANCE, 0.05).check(0.0, line, 0, (0.0, 0.7, 0.0), cm, [standing]) is not None


def test_a_side_the_lane_found_just_clear_is_clear_to_the_replanner_too():
    """The lane judges the room to a wall on the costmap's float32 field; a side whose cells lie
    exactly the clearance from it is clear there, and must be here too (read in float64 it was
    just too close, and dev ``standing`` 26 got a detour round the other side)."""
    from dompi.planning import Footprint
    from services.planner.lane import LaneShift

    cm = costmap_with(box=(2.9, -0.2, 3.2, 0.2))
    ys = cm.origin[1] + (np.arange(cm.n) + 0.5) * cm.res
    col = int((3.0 - cm.origin[0]) / cm.res)
    exact = ys[(cm.distance[:, col] == np.float32(CLEARANCE)) & (ys > 0)]
    assert len(exact), "the field has cells exactly the clearance above the box"
    side = straight_line((0.0, 0.0), (10.0, 0.0), 0.05)
    side[:, 1] = exact[0]
    lane = LaneShift(P.lane, Footprint().half_width)
    assert lane._static_room(side[None], cm.distance, cm.origin, cm.res).min() >= 0.0   # lane: clear
    standing = Track(id=1, x=3.15, y=0.0, radius=0.25, covariance=np.eye(4) * 0.01,
                     confirmed=True, structure=True)
    line = straight_line((0.0, 0.0), (10.0, 0.0), 0.05)
    rp = Replanner(P.replan, CLEARANCE, 0.05)
    assert rp.check(0.0, line, 0, (0.0, exact[0], 0.0), cm, [standing], followed=side) is None


def test_a_box_face_the_costmap_cleared_is_remembered_and_gone_round():
    """Beams grazing a face the robot drives along clear it from the costmap; the replanner
    remembers it (marked for memory_min_marked_s on end) for memory_s, so its detour does not
    cut through the box."""
    box = (1.5, -0.5, 2.5, 0.5)
    line = straight_line((0.0, 0.0), (10.0, 0.0), 0.05)
    far = straight_line((0.0, -3.0), (10.0, -3.0), 0.05)           # a path that needs nothing
    lost = costmap_with()                                             # the box is gone from it

    def seen_for(rp, seconds, t0=0.0):
        for t in np.arange(t0, t0 + seconds + 1e-9, 0.1):
            assert rp.check(float(t), far, 0, (0.0, -3.0, 0.0), costmap_with(box=box)) is None

    rp = Replanner(P.replan, CLEARANCE, 0.05)
    seen_for(rp, P.replan.memory_min_marked_s)
    assert len(rp.memory) > 100
    new = rp.check(5.0, line, 0, (0.0, 0.0, 0.0), lost)
    assert new is not None and rp.blocked is None
    assert clearance_along(costmap_with(box=box), new).min() >= CLEARANCE - lost.res
    later = Replanner(P.replan, CLEARANCE, 0.05)
    seen_for(later, P.replan.memory_min_marked_s)
    assert later.check(P.replan.memory_s + 2.0, line, 0, (0.0, 0.0, 0.0), lost) is None   # forgotten
    brief = Replanner(P.replan, CLEARANCE, 0.05)                      # marked for a moment: a walker
    seen_for(brief, P.replan.memory_min_marked_s / 2)
    assert len(brief.memory) == 0 and brief.check(5.0, line, 0, (0.0, 0.0, 0.0), lost) is None
    reset = Replanner(P.replan, CLEARANCE, 0.05)                      # a new goal, or an episode
    seen_for(reset, P.replan.memory_min_marked_s)
    reset.reset()
    assert len(reset.memory) == 0 and reset.check(5.0, line, 0, (0.0, 0.0, 0.0), lost) is None
    off = Replanner(dataclasses.replace(P.replan, memory_s=0.0), CLEARANCE, 0.05)
    seen_for(off, P.replan.memory_min_marked_s)
    assert off.check(5.0, line, 0, (0.0, 0.0, 0.0), lost) is None and len(off.memory) == 0


def test_a_wall_across_the_window_is_blocked_and_says_where():
    cm = costmap_with(wall_x=2.0)
    line = straight_line((0.0, 0.0), (10.0, 0.0), 0.05)
    rp = Replanner(P.replan, CLEARANCE, 0.05)
    assert rp.check(0.0, line, 0, (0.0, 0.0, 0.0), cm) is None
    assert rp.blocked is not None and rp.blocked.startswith("blocked:")
    assert "(1.8, 0.0)" in rp.blocked or "(1.7, 0.0)" in rp.blocked, rp.blocked


def test_no_progress_for_a_while_is_blocked_until_it_moves_again():
    rp = Replanner(P.replan, CLEARANCE, 0.05)
    for t in np.arange(0.0, P.replan.stall_s + 1.0, 0.5):
        rp.progress(float(t), 5.0)
    assert rp.blocked and rp.blocked.startswith("blocked: no progress")
    rp.progress(20.0, 4.0)
    assert rp.blocked is None


def test_grid_path_goes_round_and_fails_when_shut():
    cm = costmap_with(box=(1.5, -1.0, 2.5, 1.0))
    res = cm.res
    cell = lambda x, y: (int((y - cm.origin[1]) // res), int((x - cm.origin[0]) // res))
    cells = grid_path(cm.distance, cell(0.0, 0.0), cell(3.5, 0.0), CLEARANCE)
    assert cells is not None and cells[0][0] == cell(0.0, 0.0)[0] // 2 * 2 + 1
    shut = costmap_with(wall_x=2.0)
    assert grid_path(shut.distance, cell(0.0, 0.0), cell(3.5, 0.0), CLEARANCE) is None


def test_standard_mppi_without_path_or_map_drives_round_the_box_of_static():
    """The live case in the lockstep bench: no route and no map given, the straight line runs
    into the block; without replanning the robot stops at it (the issue's mppi run)."""
    from sim.bench.batch import scenario_episode
    from sim.bench.episode import run_episode
    from sim.config import load_config
    from sim.bench.registry import make_planner, make_tracks

    class Mapless:
        def __init__(self, inner):
            self.inner, self.name = inner, inner.name

        def reset(self, rng):
            self.inner.reset(rng)

        def plan(self, obs):
            return self.inner.plan(dataclasses.replace(obs, path=np.zeros((0, 3)), static_map=None))

    episode = scenario_episode("static", 0, 0)
    result = run_episode(episode, Mapless(make_planner("mppi")), make_tracks("none"), 0, 0,
                         load_config(), record=False)
    assert result.outcome == "success", (result.outcome, result.collided_with)


def test_the_warm_up_leaves_nothing_in_the_memory():
    """The warm-up plans made-up scenes (a wall 2 m ahead, a ring of obstacles) at the wall
    clock's time; remembered, they stood in the first goal's way for memory_s (the planner
    service drove its first goal saying 'blocked: the path is shut at (1.6, 0.0)')."""
    from dompi.planning import Footprint
    from services.planner.do_mppi import MPPIPlanner

    planner = MPPIPlanner(P)
    planner.warm_up(Footprint())
    assert planner.replanner is not None and len(planner.replanner.memory) == 0


def l_corridor():
    """Seen from inside, as a scan shows it: a corridor 2 m wide along x that turns north at
    x 2..4. The inner corner's far side (x < 2, y > 1) was never seen, so it is free, and it
    can be reached from nowhere inside the window."""
    cm = costmap_with()
    n, res = cm.n, cm.res
    xs = cm.origin[0] + (np.arange(n) + 0.5) * res
    ys = cm.origin[1] + (np.arange(n) + 0.5) * res
    gx, gy = np.meshgrid(xs, ys)
    lethal = (np.abs(gy + 1.0) < 0.05) & (gx < 4.05)                     # south wall
    lethal |= (np.abs(gy - 1.0) < 0.05) & (gx < 2.05)                    # north wall, to the corner
    lethal |= (np.abs(gx - 4.0) < 0.05) & (gy > -1.05)                   # the outer wall, north
    lethal |= (np.abs(gx - 2.0) < 0.05) & (gy > 0.95)                    # the inner wall, north
    from scipy.ndimage import distance_transform_edt
    cm.marks = lethal.astype(np.uint8)
    cm.distance = (distance_transform_edt(~lethal) * res).astype(np.float32)
    return cm


def test_a_line_through_an_l_corridors_inner_corner_goes_round_it_towards_the_goal():
    # live, without a map: the straight line to a goal round the corner runs through the
    # inner wall, and every point past that wall in the window lies in space that cannot be
    # reached. The path goes the way the window shows towards the goal instead, not blocked
    cm = l_corridor()
    goal = (3.0, 6.0)                                                    # beyond the window
    line = straight_line((0.0, 0.0), goal, 0.05)
    rp = Replanner(P.replan, CLEARANCE, 0.05)
    new = rp.check(0.0, line, 0, (0.0, 0.0, 0.0), cm)
    assert new is not None and rp.blocked is None
    assert np.hypot(*(new[0, :2] - [0.0, 0.0])) < 0.1 and np.allclose(new[-1, :2], goal)
    inside = new[(np.abs(new[:, 0] - cm.origin[0] - 4.0) < 3.9) & (np.abs(new[:, 1] - cm.origin[1] - 4.0) < 3.9)]
    assert clearance_along(cm, inside).min() >= CLEARANCE - cm.res       # clear while it is seen
    leg = new[(new[:, 1] > 1.5) & (new[:, 1] < 3.8)]
    assert len(leg) and leg[:, 0].min() > 2.0 + CLEARANCE - cm.res and leg[:, 0].max() < 4.0 - CLEARANCE + cm.res
    # a goal in the window is gone to; a wall across everything is still blocked (above)
    near = straight_line((0.0, 0.0), (3.0, 3.0), 0.05)
    to_goal = Replanner(P.replan, CLEARANCE, 0.05).check(0.0, near, 0, (0.0, 0.0, 0.0), cm)
    assert to_goal is not None and np.allclose(to_goal[-1, :2], (3.0, 3.0))
    assert clearance_along(cm, to_goal).min() >= CLEARANCE - cm.res


def test_grid_toward_ends_at_a_goal_it_reaches_else_nearest_it():
    cm = l_corridor()
    res = cm.res
    at = lambda x, y: ((y - cm.origin[1]) / res, (x - cm.origin[0]) / res)
    start = tuple(int(v) for v in at(0.0, 0.0))
    cells, reached = grid_toward(cm.distance, start, at(3.0, 3.0), CLEARANCE)
    assert reached and abs(cells[-1][0] - at(3.0, 3.0)[0]) <= 2 and abs(cells[-1][1] - at(3.0, 3.0)[1]) <= 2
    cells, reached = grid_toward(cm.distance, start, at(3.0, 6.0), CLEARANCE)   # off the grid
    y_end = cm.origin[1] + (cells[-1][0] + 0.5) * res
    x_end = cm.origin[0] + (cells[-1][1] + 0.5) * res
    assert not reached and y_end > 3.7 and 2.0 < x_end < 4.0             # up the corridor's leg
    # the goal behind the inner wall, in the corner's unseen far side: not reached, and the
    # cell nearest it that can be, not one through the wall
    cells, reached = grid_toward(cm.distance, start, at(1.0, 2.0), CLEARANCE)
    assert not reached
    r, c = cells[-1]
    assert cm.distance[r, c] >= CLEARANCE - res and cm.origin[1] + (r + 0.5) * res < 1.0


@pytest.mark.timeout(600)
def test_without_a_map_the_robot_keeps_the_side_it_took_past_someone_standing():
    """Dev ``standing`` run 26: a 2.3 m corridor, someone standing on its centre line, no map
    (as live). The lane takes the robot to one side; the detour searched round her (structure
    to the tracker) went round the other and pulled the robot back to the middle, where it
    crawled at the slowest pace (26.3 s against 20.5 s with the map). It keeps its side now."""
    from sim.bench.batch import run_batch, scenario_episode
    from sim.bench.encounters import default_planner
    from sim.encounters import SPLITS, key

    name, seed, run = key("standing"), SPLITS["dev"], 26
    (person,) = scenario_episode(name, seed, run).pedestrians
    person_x, person_y = person.waypoints[0]
    assert person.speed_mps == 0.0 and abs(person_y) < 0.05, "the drawing: standing mid-corridor"
    e = run_batch([name], [default_planner()], 1, seed, workers=1, tracks="tracker",
                  progress=False, safety=True, first_run=run, known_map=False)[0]
    assert e.success, e.outcome
    t, x, y = e.trajectory[:, 0], e.trajectory[:, 1], e.trajectory[:, 2]
    side = np.sign(y[np.argmax(np.abs(y) > 0.5)])             # the side it first took
    passing = (t > t[np.argmax(np.abs(y) > 0.5)]) & (x < person_x)
    assert passing.any() and (side * y[passing]).min() > 0.3, "pulled back across the corridor"


def test_near_the_goal_the_lanes_last_path_is_not_handed_to_the_replanner():
    """Within the goal critics' range the lane does not run and the critics follow the path
    itself; the side the lane took before is stale there and must not excuse a detour."""
    from dompi.msgs import Goal, Scan
    from dompi.planning import Footprint, Observation
    from sim.bench.encounters import default_planner
    from sim.bench.registry import make_planner

    planner = make_planner(default_planner())
    planner.reset(np.random.default_rng(0))
    goal = Goal(x=8.0, y=0.0)
    free = np.full(720, 12.0, np.float32)
    standing = Track(id=1, x=2.0, y=0.0, radius=0.25, covariance=np.eye(4) * 0.01, confirmed=True)

    def cycle(t, x):
        scan = Scan(stamp=t, angle_min=-math.pi, angle_increment=2 * math.pi / 720, ranges=free)
        planner.plan(Observation(t=t, pose=np.array([x, 0.0, 0.0]), velocity=np.zeros(2), goal=goal,
                                 path=np.zeros((0, 3)), footprint=Footprint(), scan=scan,
                                 scan_pose=np.array([x, 0.0, 0.0]), tracks=[standing]))

    cycle(1.0, 0.0)                                   # builds the lane and replanner
    handed, check = [], planner.replanner.check
    planner.replanner.check = lambda *a, **kw: handed.append(kw.get("followed")) or check(*a, **kw)
    cycle(1.1, 0.2)                                   # the lane has taken a side round her
    assert handed[-1] is not None, "the lane's path is handed on while the lane runs"
    cycle(1.2, 7.5)                                   # within 1 m of the goal: no lane
    cycle(1.3, 7.5)
    assert handed[-1] is None
