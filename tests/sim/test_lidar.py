"""The lidar model against analytic ranges, and its noise and dropouts against their settings."""

from __future__ import annotations

import math

import numpy as np

from dompi.planning import Footprint
from sim.lidar import HIT_NONE, HIT_STATIC, LidarModel, LidarParams, cast_rays
from sim.pedestrians import Crowd, PedestrianSpec
from sim.robot import DiffDriveRobot, RobotParams
from sim.world import Circle, StaticWorld, World, wall

EXACT = LidarParams(noise_fraction=0.0, dropout_probability=0.0)


def world_with(walls=(), circles=(), peds=(), pose=(0.0, 0.0, 0.0)):
    static = StaticWorld(list(walls), list(circles), (-20, -20, 20, 20))
    specs = [PedestrianSpec(id=i + 1, waypoints=np.array([p, p]), speed_mps=0.0, radius_m=r)
             for i, (p, r) in enumerate(peds)]
    return World(static, DiffDriveRobot(RobotParams(), *pose), Crowd(specs), Footprint())


def beam(lidar: LidarModel, angle: float) -> int:
    return int(round((angle - lidar.angle_min) / lidar.angle_increment)) % lidar.p.beams


def test_circle_ranges_match_the_analytic_chord():
    lidar = LidarModel(EXACT)
    world = world_with(circles=[Circle(4.0, 0.0, 0.5)])
    scan, hits = lidar.scan(world, np.random.default_rng(0), 0.0)
    for i in range(lidar.p.beams):
        a = lidar.beam_angles[i]
        # distance along direction a to the circle |p - c| = r, from the quadratic
        b = 4.0 * math.cos(a)
        disc = b * b - (16.0 - 0.25)
        if disc >= 0 and b - math.sqrt(disc) > 0:
            assert math.isclose(scan.ranges[i], b - math.sqrt(disc), abs_tol=1e-5)
            assert hits[i] == HIT_STATIC
        else:
            assert math.isinf(scan.ranges[i]) and hits[i] == HIT_NONE


def test_wall_ranges_follow_one_over_cosine_and_rotate_with_the_robot():
    lidar = LidarModel(EXACT)
    for yaw in (0.0, 0.7):
        # the wall x = 5 in the world; the robot turned by yaw sees it at beam angle -yaw
        world = world_with(walls=[wall(5.0, -30.0, 5.0, 30.0, thickness=0.2)], pose=(0.0, 0.0, yaw))
        scan, _ = lidar.scan(world, np.random.default_rng(0), 0.0)
        for world_angle in np.linspace(-1.0, 1.0, 9):
            i = beam(lidar, world_angle - yaw)
            a = lidar.beam_angles[i] + yaw
            assert math.isclose(scan.ranges[i], 4.9 / math.cos(a), rel_tol=1e-5)


def test_nearest_surface_occludes_what_is_behind():
    lidar = LidarModel(EXACT)
    world = world_with(walls=[wall(6.0, -5.0, 6.0, 5.0)], peds=[((3.0, 0.0), 0.3)])
    scan, hits = lidar.scan(world, np.random.default_rng(0), 0.0)
    i = beam(lidar, 0.0)
    assert math.isclose(scan.ranges[i], 2.7, abs_tol=1e-5)
    assert hits[i] == 0, "the pedestrian, not the wall, must be hit"
    j = beam(lidar, 0.5)
    assert math.isclose(scan.ranges[j], 5.95 / math.cos(lidar.beam_angles[j]), rel_tol=1e-5)
    assert hits[j] == HIT_STATIC


def test_returns_outside_the_range_limits_are_no_return():
    lidar = LidarModel(EXACT)
    world = world_with(circles=[Circle(0.3, 0.0, 0.2), Circle(-14.0, 0.0, 0.5)])
    scan, hits = lidar.scan(world, np.random.default_rng(0), 0.0)
    assert math.isinf(scan.ranges[beam(lidar, 0.0)]), "0.1 m is inside range_min (0.15 m)"
    assert math.isinf(scan.ranges[beam(lidar, math.pi)]), "13.5 m is beyond range_max (12 m)"
    assert hits[beam(lidar, 0.0)] == HIT_NONE
    assert scan.encode()  # a valid Scan message: +inf, never NaN


def test_noise_and_dropouts_follow_their_parameters():
    lidar = LidarModel(LidarParams(noise_fraction=0.01, dropout_probability=0.05))
    world = world_with(walls=[wall(-8, -8, 8, -8), wall(8, -8, 8, 8), wall(8, 8, -8, 8), wall(-8, 8, -8, -8)])
    exact, _ = LidarModel(EXACT).scan(world, np.random.default_rng(0), 0.0)
    rng = np.random.default_rng(1)
    rel, dropped = [], 0
    for _ in range(20):
        scan, _ = lidar.scan(world, rng, 0.0)
        ok = np.isfinite(scan.ranges)
        dropped += int((~ok).sum())
        rel.append((scan.ranges[ok] - exact.ranges[ok]) / exact.ranges[ok])
    rel = np.concatenate(rel)
    assert 0.009 < rel.std() < 0.011, rel.std()
    assert abs(rel.mean()) < 0.001
    assert 0.04 < dropped / (20 * lidar.p.beams) < 0.06


def test_cast_rays_reports_the_pedestrian_index():
    d, hit = cast_rays(0.0, 0.0, np.array([0.0, math.pi / 2]), np.zeros((0, 4)), np.zeros((0, 3)),
                       np.array([[0.0, 3.0, 0.5], [2.0, 0.0, 0.5]]))
    assert list(hit) == [1, 0]
    assert np.allclose(d, [1.5, 2.5])
