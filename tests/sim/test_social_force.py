"""Reactive people (Helbing & Molnár's social force model) steer round the robot; blind ones don't."""

from __future__ import annotations

import math

import numpy as np

from dompi.planning import Footprint
from sim import social_force as sf
from sim.pedestrians import Crowd, PedestrianSpec
from sim.robot import DiffDriveRobot, RobotParams
from sim.world import StaticWorld, World, wall

DT = 0.05


def walk_at_standing_robot(reactive: bool, offset: float = 0.05, walls=()) -> World:
    spec = PedestrianSpec(id=1, waypoints=np.array([[5.0, offset], [-5.0, offset]]), speed_mps=1.2,
                          radius_m=0.25, reactive=reactive)
    static = StaticWorld(list(walls), [], (-6.0, -3.0, 6.0, 3.0))
    world = World(static, DiffDriveRobot(RobotParams()), Crowd([spec]), Footprint())
    rng = np.random.default_rng(0)
    for _ in range(240):
        world.step(0.0, 0.0, DT, rng)
        if world.collided:
            break
    return world


def test_a_blind_person_walks_into_a_standing_robot_a_reactive_one_walks_round_it():
    assert walk_at_standing_robot(reactive=False, offset=0.2).collided
    world = walk_at_standing_robot(reactive=True, offset=0.2)
    assert not world.collided
    assert world.crowd.pos[0, 0] < -1.0, "they passed it and went on their way"


def test_a_reactive_person_keeps_off_the_walls_of_a_corridor():
    walls = [wall(-6.0, 0.7, 6.0, 0.7), wall(-6.0, -0.7, 6.0, -0.7)]
    spec = PedestrianSpec(id=1, waypoints=np.array([[-5.0, 0.35], [5.0, 0.35]]), speed_mps=1.2,
                          radius_m=0.25, reactive=True)
    crowd = Crowd([spec])
    static = StaticWorld(walls, [], (-6.0, -3.0, 6.0, 3.0))
    ys = []
    for k in range(160):
        crowd.step(k * DT, DT, np.random.default_rng(k), None, static.box_edges)
        ys.append(crowd.pos[0, 1])
    assert max(ys) < 0.65 - 0.05, "pushed off the wall they were walking towards"


def test_the_pair_force_repels_and_fades_with_distance():
    near = sf.pair_force(np.array([0.5, 0.0]), np.zeros(2))
    far = sf.pair_force(np.array([2.0, 0.0]), np.zeros(2))
    assert near[0] > 0 and abs(near[1]) < 1e-6, "pushed away along the line between them"
    assert 0 < far[0] < near[0] / 10
    # someone about to pass you (their ellipse reaches past you) pushes you aside harder than
    # someone walking away
    towards = sf.pair_force(np.array([1.0, 0.3]), np.array([1.0, 0.0]))
    away = sf.pair_force(np.array([1.0, 0.3]), np.array([-1.0, 0.0]))
    assert towards[1] > away[1] > 0


def test_a_force_from_behind_counts_less():
    ahead_force = np.array([-1.0, 0.0])     # the source is ahead, pushing back
    behind_force = np.array([1.0, 0.0])
    heading = np.array([1.0, 0.0])
    assert sf.weight(heading, ahead_force) == 1.0
    assert sf.weight(heading, behind_force) == sf.C_BEHIND
    assert math.isclose(sf.PHI_RAD, math.radians(100.0))
