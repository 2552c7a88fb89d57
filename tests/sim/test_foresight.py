"""The foresight judge: a contact no robot at these limits could avoid is called so, one any
robot could avoid is not, and an escape it finds passes the world's exact collision test."""

from __future__ import annotations

import numpy as np

from dompi.planning import Footprint
from sim.bench.foresight import people_future, planner_limits, search
from sim.pedestrians import PedestrianSpec
from sim.scenario import Episode, densify
from sim.world import StaticWorld, wall

DT = 0.05


def corridor(width: float, person: PedestrianSpec) -> Episode:
    h = width / 2
    walls = [wall(-6, -h, 12, -h), wall(-6, h, 12, h)]
    static = StaticWorld(walls, [], (-6.5, -h - 0.5, 12.5, h + 0.5))
    return Episode(name="t", seed=0, timeout_s=20, start=(0, 0, 0), goal=(10, 0, None),
                   goal_tolerance_m=0.25, route=densify(np.array([[0.0, 0.0], [10.0, 0.0]])),
                   static=static, pedestrians=[person])


def from_behind(y: float, speed: float = 1.5) -> PedestrianSpec:
    return PedestrianSpec(id=1, waypoints=np.array([[-2.0, y], [12.0, y]]), speed_mps=speed,
                          radius_m=0.25)


def test_someone_faster_from_behind_in_a_corridor_the_robot_just_fits_is_unavoidable():
    # 0.8 m wide: 0.15 m beside the 0.5 m body, the walker on the robot's line at 1.5 m/s
    # (the robot's top speed is 0.8): nowhere to go
    v = search(corridor(0.8, from_behind(0.0)), np.random.default_rng(0), 4.0, DT, planner_limits())
    assert v.avoidable is False
    assert v.cleared_s < 2.0


def test_the_same_walker_in_a_wide_corridor_is_avoidable_and_the_escape_is_exact():
    ep = corridor(3.0, from_behind(0.0))
    v = search(ep, np.random.default_rng(0), 4.0, DT, planner_limits())
    assert v.avoidable is True
    # the escape, checked here again against the walker's true positions and the walls
    future, radii = people_future(ep, np.random.default_rng(0), DT, len(v.trajectory) - 1)
    fp = Footprint()
    from dompi.geometry import rect_circle_distance
    for k, (_, x, y, th, vel, w) in enumerate(v.trajectory):
        gap = rect_circle_distance(x, y, th, fp.half_length, fp.half_width,
                                   future[k, :, 0], future[k, :, 1], radii)
        assert gap.min() >= 0.0
        assert ep.static.clearance(x, y, th, fp) > 0.0
        assert -0.1 - 1e-9 <= vel <= 0.8 + 1e-9 and abs(w) <= 1.0 + 1e-9
    assert abs(v.trajectory[-1, 2]) > 0.3        # it had to leave the walker's line


def test_a_walker_beside_the_line_needs_no_escape():
    v = search(corridor(3.0, from_behind(0.9)), np.random.default_rng(0), 4.0, DT, planner_limits())
    assert v.avoidable is True
