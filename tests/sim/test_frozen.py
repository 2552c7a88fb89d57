"""Frozen time: standing still while a way past is open counts; waiting for a blocked way does not."""

from __future__ import annotations

import numpy as np

from dompi.planning import Command, Footprint
from sim.bench.metrics import Recorder
from sim.bench.passage import PassageCheck
from sim.pedestrians import Crowd, PedestrianSpec
from sim.robot import DiffDriveRobot, RobotParams
from sim.scenario import Episode, densify
from sim.world import StaticWorld, World, wall

DT = 0.05


def corridor_with(person_y: float, width: float = 2.2) -> Episode:
    h = width / 2
    walls = [wall(-2, -h, 12, -h), wall(-2, h, 12, h), wall(-2, -h, -2, h), wall(12, -h, 12, h)]
    static = StaticWorld(walls, [], (-2.5, -h - 0.5, 12.5, h + 0.5))
    spec = PedestrianSpec(id=1, waypoints=np.array([[5.0, person_y]]), speed_mps=0.0, radius_m=0.25)
    return Episode(name="t", seed=0, timeout_s=20, start=(0, 0, 0), goal=(10, 0, None),
                   goal_tolerance_m=0.25, route=densify(np.array([[0.0, 0.0], [10.0, 0.0]])),
                   static=static, pedestrians=[spec])


def stand_still(ep: Episode, seconds: float = 6.0) -> float:
    world = World(ep.static, DiffDriveRobot(RobotParams(), 3.5, 0.0, 0.0), Crowd(ep.pedestrians), Footprint())
    rec = Recorder(ep, record_pedestrians=False)
    rng = np.random.default_rng(0)
    for _ in range(int(seconds / DT)):
        rec.step(world, Command(0.0, 0.0))
        world.step(0.0, 0.0, DT, rng)
    return rec.frozen_s


def test_standing_beside_an_open_passage_is_frozen_after_two_seconds():
    # the person leaves 1.05 + 0.55 − 0.25 = 1.35 m on one side: the 0.5 m robot fits
    frozen = stand_still(corridor_with(person_y=0.55))
    assert 3.5 <= frozen <= 4.0, f"6 s standing, 2 s allowed: {frozen}"


def test_waiting_where_nobody_could_pass_is_not_frozen():
    assert stand_still(corridor_with(person_y=0.0, width=1.4)) == 0.0


def test_the_passage_check_sees_the_gap_and_a_blocked_corridor():
    ep = corridor_with(0.0)
    check = PassageCheck(ep.static, half_width_m=0.25)
    assert check.open((3.5, 0.0), (10.0, 0.0), np.array([[5.0, 0.0, 0.25]]))
    # a second person closing the other gap
    assert not check.open((3.5, 0.0), (10.0, 0.0), np.array([[5.0, 0.0, 0.25], [5.0, 0.75, 0.3],
                                                               [5.0, -0.75, 0.3]]))
