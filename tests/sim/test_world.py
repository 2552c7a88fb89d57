"""Robot dynamics, pedestrian motion, collisions and the static map."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dompi.planning import Footprint
from sim.pedestrians import Crowd, PedestrianSpec
from sim.robot import DiffDriveRobot, RobotParams
from sim.world import Box, Circle, StaticWorld, World, wall

DT = 0.05


def test_robot_respects_acceleration_limit_and_reaches_the_command():
    p = RobotParams(max_accel_mps2=1.0, lag_s=0.1)
    r = DiffDriveRobot(p)
    speeds = []
    for _ in range(60):
        r.step(0.8, 0.0, DT)
        speeds.append(r.v)
    assert max(np.diff([0.0] + speeds)) <= 1.0 * DT + 1e-12, "accelerated faster than the limit"
    assert math.isclose(speeds[-1], 0.8, abs_tol=1e-3)
    assert math.isclose(r.y, 0.0, abs_tol=1e-12) and r.x > 1.5


def test_robot_clamps_commands_to_its_limits():
    r = DiffDriveRobot(RobotParams(max_speed_mps=1.0, max_yaw_rate_rps=1.5))
    for _ in range(200):
        r.step(5.0, -9.0, DT)
    assert math.isclose(r.v, 1.0, abs_tol=1e-6) and math.isclose(r.w, -1.5, abs_tol=1e-6)


def test_turning_in_place_keeps_position_and_wraps_heading():
    r = DiffDriveRobot(RobotParams(lag_s=0.0))
    for _ in range(200):
        r.step(0.0, 1.0, DT)
    assert math.hypot(r.x, r.y) < 1e-12
    assert -math.pi <= r.theta <= math.pi


def test_constant_arc_follows_the_analytic_circle():
    r = DiffDriveRobot(RobotParams(lag_s=0.0))
    r.v, r.w = 0.5, 0.5  # already moving: radius 1 m
    for k in range(1, 201):
        r.step(0.5, 0.5, DT)
        t = k * DT
        assert math.hypot(r.x - math.sin(0.5 * t), r.y - (1 - math.cos(0.5 * t))) < 1e-4


def test_pedestrians_delay_walk_waypoints_and_stop_and_go():
    specs = [
        PedestrianSpec(1, np.array([[0.0, 0.0], [1.0, 0.0]]), speed_mps=1.0, start_delay_s=0.5),
        PedestrianSpec(2, np.array([[0.0, 0.0], [0.5, 0.0], [0.5, 0.5]]), speed_mps=1.0),
        PedestrianSpec(3, np.array([[0.0, 0.0], [100.0, 0.0]]), speed_mps=1.0, walk_s=1.0, stop_s=1.0),
    ]
    crowd = Crowd(specs)
    rng = np.random.default_rng(0)
    positions = []
    for k in range(80):
        crowd.step(k * DT, DT, rng)
        positions.append(crowd.pos.copy())
    positions = np.array(positions)
    assert np.allclose(positions[8, 0], [0.0, 0.0]), "must wait out its start delay"
    assert np.allclose(positions[-1, 0], [1.0, 0.0]), "must stop at its last waypoint"
    assert np.allclose(positions[-1, 1], [0.5, 0.5])
    assert math.isclose(positions[19, 2, 0], 1.0, abs_tol=1e-9)   # walked 1 s
    assert math.isclose(positions[39, 2, 0], 1.0, abs_tol=1e-9)   # stood 1 s
    assert math.isclose(positions[59, 2, 0], 2.0, abs_tol=1e-9)   # walked again


def test_collision_with_a_pedestrian_and_with_a_wall():
    static = StaticWorld([wall(3.0, -2.0, 3.0, 2.0)], [], (-5, -5, 5, 5))
    ped = PedestrianSpec(1, np.array([[1.5, 2.0], [1.5, -2.0]]), speed_mps=1.0)
    world = World(static, DiffDriveRobot(RobotParams(), 1.5, 0.0), Crowd([ped]), Footprint())
    rng = np.random.default_rng(0)
    for _ in range(40):
        world.step(0.0, 0.0, DT, rng)
        if world.collided:
            break
    assert world.collided and world.collided_with == "pedestrian 1"
    # the pedestrian's edge first touches the footprint's top edge (y = 0.25) at y = 0.55
    assert math.isclose(world.crowd.pos[0, 1], 0.55, abs_tol=DT + 1e-9)

    world = World(static, DiffDriveRobot(RobotParams(), 2.0, 0.0), Crowd([]), Footprint())
    for _ in range(100):
        world.step(0.5, 0.0, DT, rng)
        if world.collided:
            break
    assert world.collided_with == "static obstacle"
    assert 2.65 - 0.05 <= world.robot.x + 0.30 <= 2.95 + 0.05, "stops at the wall's face"


def test_occupancy_grid_covers_every_obstacle():
    static = StaticWorld([Box(1.0, 1.0, 1.0, 0.4, 0.3)], [Circle(-1.0, -1.0, 0.3)], (-2, -2, 2, 2))
    grid = static.occupancy_grid(0.05)
    assert grid.shape == (80, 80)
    rng = np.random.default_rng(0)
    pts = rng.uniform(-2, 2, size=(20000, 2))
    from dompi.geometry import rect_point_signed_distance

    in_box = rect_point_signed_distance(pts[:, 0], pts[:, 1], 1.0, 1.0, 0.3, 0.5, 0.2) <= 0
    in_circle = np.hypot(pts[:, 0] + 1, pts[:, 1] + 1) <= 0.3
    occ = grid.occupied_at(pts[:, 0], pts[:, 1])
    assert occ[in_box | in_circle].all(), "a point inside an obstacle fell in a free cell"
    far = (rect_point_signed_distance(pts[:, 0], pts[:, 1], 1.0, 1.0, 0.3, 0.5, 0.2) > 0.08) & (
        np.hypot(pts[:, 0] + 1, pts[:, 1] + 1) > 0.38)
    assert not occ[far].any(), "the grid must not inflate obstacles by more than a cell"


def _contact(robot_cmd, person_from, person_to, person_speed, quick_stop=False):
    """Step a robot commanded ``robot_cmd`` and one person walking until they touch; the world."""
    robot = DiffDriveRobot(RobotParams(lag_s=0.0, max_accel_mps2=100.0))
    crowd = Crowd([PedestrianSpec(1, np.array([person_from, person_to]), speed_mps=person_speed,
                                  radius_m=0.3)])
    world = World(StaticWorld([], [], (-10, -10, 10, 10)), robot, crowd, Footprint(0.6, 0.5))
    rng = np.random.default_rng(0)
    for _ in range(400):
        world.step(*robot_cmd, DT, rng, quick_stop)
        if world.collided:
            return world
    raise AssertionError("they never touched")


def test_a_robot_standing_still_and_walked_into_is_a_passive_contact():
    from sim.bench.metrics import collision_kind

    w = _contact((0.0, 0.0), [3.0, 0.0], [-3.0, 0.0], 1.2)
    assert w.contact_speed == 0.0 and collision_kind(w) == "passive"
    # backing away from someone faster than the robot is passive too: it moves away from them
    w = _contact((-0.3, 0.0), [3.0, 0.0], [-3.0, 0.0], 1.4)
    assert w.contact_speed < 0.0 and collision_kind(w) == "passive"


def test_a_robot_driving_into_a_person_is_an_active_contact_even_a_standing_one():
    from sim.bench.metrics import collision_kind

    w = _contact((0.6, 0.0), [2.0, 0.0], [3.0, 0.0], 0.0)
    assert w.contact_speed == pytest.approx(0.6, abs=1e-6) and collision_kind(w) == "active"
    # turning in place into someone beside the front corner: the corner's speed counts
    w = _contact((0.0, 1.5), [0.2, 0.6], [0.2, 1.6], 0.0)
    assert w.contact_speed > 0.1 and collision_kind(w) == "active"


def test_a_quick_stop_brakes_at_the_firmware_ramp_not_the_normal_limit():
    p = RobotParams(lag_s=0.0, max_accel_mps2=1.5, quick_stop_decel_mps2=6.0)
    normal, quick = DiffDriveRobot(p), DiffDriveRobot(p)
    normal.v = quick.v = 0.8
    normal.step(0.0, 0.0, DT)
    quick.step(0.0, 0.0, DT, quick_stop=True)
    assert normal.v == pytest.approx(0.8 - 1.5 * DT) and quick.v == pytest.approx(0.8 - 6.0 * DT)
    # the bit never makes the robot speed up faster
    quick.step(0.8, 0.0, DT, quick_stop=True)
    assert quick.v == pytest.approx(0.8 - 6.0 * DT + 1.5 * DT)
