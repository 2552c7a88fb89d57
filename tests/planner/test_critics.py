"""Each critic on constructed trajectories; the dynamic critic's geometry against brute force."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from dompi.msgs import Track
from dompi.planning import Footprint
from services.planner.mppi.critics.dynamic_obstacles import (DynamicObstaclesCritic, DynamicObstaclesParams,
                                                             predict)
from services.planner.mppi.critics.goal import GoalCritic
from services.planner.mppi.critics.goal_angle import GoalAngleCritic
from services.planner.mppi.critics.obstacles import ObstaclesCritic, ObstaclesParams
from services.planner.mppi.critics.path_align import PathAlignCritic
from services.planner.mppi.critics.path_follow import PathFollowCritic
from services.planner.mppi.critics.prefer_forward import PreferForwardCritic
from services.planner.reference_path import straight_line

from helpers import critic_data, params

FP = Footprint()


def line_traj(y: float, speed: float = 0.8, T: int = 30, yaw: float = 0.0):
    t = np.arange(1, T + 1) * 0.05
    return np.stack([speed * t * math.cos(yaw), y + speed * t * math.sin(yaw), np.full(T, yaw)], -1)


@settings(max_examples=300, deadline=None)
@given(st.floats(-2, 2), st.floats(-2, 2), st.floats(-math.pi, math.pi),
       st.floats(-2, 2), st.floats(-2, 2), st.floats(0.05, 0.8))
def test_dynamic_critic_collision_matches_brute_force_geometry(x, y, yaw, ox, oy, r):
    traj = np.array([[[x, y, yaw]]], dtype=np.float32)
    data = critic_data(traj, obstacles=[[[ox, oy]]], radii=[[r]])
    DynamicObstaclesCritic(DynamicObstaclesParams(), collision_cost=100000.0).score(data)
    # brute force: the rectangle boundary sampled densely, plus "centre inside"
    c, s = math.cos(yaw), math.sin(yaw)
    u = np.linspace(-1, 1, 801)
    edge = np.concatenate([np.stack([u * FP.half_length, np.full_like(u, sgn * FP.half_width)], 1)
                           for sgn in (-1, 1)] +
                          [np.stack([np.full_like(u, sgn * FP.half_length), u * FP.half_width], 1)
                           for sgn in (-1, 1)])
    wx = x + c * edge[:, 0] - s * edge[:, 1]
    wy = y + s * edge[:, 0] + c * edge[:, 1]
    d_edge = np.hypot(wx - ox, wy - oy).min()
    lx, ly = c * (ox - x) + s * (oy - y), -s * (ox - x) + c * (oy - y)
    inside = abs(lx) <= FP.half_length and abs(ly) <= FP.half_width
    if abs(d_edge - r) < 2e-3 and not inside:
        return  # tangent within the sampling error: either answer is right
    expect_hit = inside or d_edge < r
    assert (data.costs[0] > 0) == expect_hit, (data.costs[0], d_edge, r, inside)


def test_dynamic_critic_uses_the_prediction_at_each_step():
    T = 30
    traj = line_traj(0.0)[None]
    # an obstacle crossing the robot's line at step 20, and a static one behind the robot
    centres = np.zeros((1, T, 2), np.float32)
    centres[0, :, 0] = 0.8 * 0.05 * 21
    centres[0, :, 1] = np.linspace(-2.0, 2.0, T) - np.linspace(-2.0, 2.0, T)[20]
    data = critic_data(traj, obstacles=centres, radii=np.full((1, T), 0.4, np.float32))
    DynamicObstaclesCritic(DynamicObstaclesParams(), collision_cost=100000.0).score(data)
    assert data.costs[0] >= 10 * 100000.0, "w_dyn · C_collision per colliding step"
    # the same obstacle frozen where it is at step 0 (2 m to the side) is no collision
    frozen = np.repeat(centres[:, :1], T, axis=1)
    data = critic_data(traj, obstacles=frozen, radii=np.full((1, T), 0.4, np.float32))
    DynamicObstaclesCritic(DynamicObstaclesParams(), collision_cost=100000.0).score(data)
    assert data.costs[0] == 0.0


def test_prediction_is_constant_velocity_from_the_track_stamp_and_radius_grows_when_asked():
    tr = Track(id=1, x=2.0, y=-1.0, vx=0.0, vy=1.0, radius=0.3, confirmed=True,
               covariance=np.diag([0.01, 0.01, 0.04, 0.04]))
    p = DynamicObstaclesParams()
    centres, radii = predict([tr], (0.0, 0.0), 0.1, 30, 0.05, p)
    assert np.allclose(centres[0, :, 1], -1.0 + 0.1 + 0.05 * np.arange(1, 31))
    assert np.allclose(radii, 0.4)
    grown = DynamicObstaclesParams(covariance_growth=True, covariance_sigmas=2.0, max_growth_m=0.5)
    _, radii = predict([tr], (0.0, 0.0), 0.0, 30, 0.05, grown)
    assert radii[0, 0] > 0.4 and np.all(np.diff(radii[0]) >= 0)
    assert radii[0, -1] <= 0.4 + 0.5 + 1e-6
    far = Track(id=2, x=50.0, y=0.0, confirmed=True, covariance=np.eye(4))
    tentative = Track(id=3, x=1.0, y=0.0, confirmed=False, covariance=np.eye(4))
    centres, _ = predict([far, tentative], (0.0, 0.0), 0.0, 30, 0.05, p)
    assert centres.shape[0] == 0, "far and unconfirmed tracks are not obstacles"


def test_soft_band_costs_a_near_miss_but_less_than_a_collision():
    T = 30
    traj = line_traj(0.0)[None]
    near = np.zeros((1, T, 2), np.float32)
    near[0, :, 0], near[0, :, 1] = 0.6, 0.25 + 0.4 + 0.3  # 0.3 m beyond R from the robot's side
    band = DynamicObstaclesParams(safety_band_m=0.8)
    data = critic_data(traj, obstacles=near, radii=np.full((1, T), 0.4, np.float32))
    DynamicObstaclesCritic(band, collision_cost=100000.0).score(data)
    assert 0 < data.costs[0] < 100.0
    data = critic_data(traj, obstacles=near, radii=np.full((1, T), 0.4, np.float32))
    DynamicObstaclesCritic(DynamicObstaclesParams(), collision_cost=100000.0).score(data)
    assert data.costs[0] == 0.0, "the paper's form has no soft cost"


def test_obstacles_critic_collision_critical_and_repulsion():
    field = np.full((160, 160), 100.0, np.float32)
    field[:, 100:] = 0.0  # lethal from x = 1.0 m on (origin -4 m, 0.05 m cells)
    from scipy.ndimage import distance_transform_edt

    field = (distance_transform_edt(field > 0) * 0.05).astype(np.float32)
    traj = np.stack([line_traj(0.0, speed=0.8), line_traj(0.0, speed=0.3), line_traj(0.0, speed=0.0)])
    data = critic_data(traj, field=field)
    ObstaclesCritic(ObstaclesParams()).score(data)
    fast, slow, still = data.costs
    assert fast >= 100000.0, "driving into the wall must cost C_collision"
    assert 0.0 < slow < 100000.0, "stopping short within the inflation costs repulsion only"
    assert still < slow
    assert not data.fail_flag
    data = critic_data(traj[:1], field=field)
    ObstaclesCritic(ObstaclesParams()).score(data)
    assert data.fail_flag, "every sample colliding raises the fail flag"


def test_path_critics_prefer_the_path_and_progress_along_it():
    path = straight_line((0.0, 0.0), (5.0, 0.0))[:100]
    on, off, slow = line_traj(0.0), line_traj(0.5), line_traj(0.0, speed=0.2)
    controls = np.zeros((3, 30, 2), np.float32)
    controls[:2, :, 0], controls[2, :, 0] = 0.8, 0.2
    for critic in (PathAlignCritic(params().path_align, goal_threshold_m=1.0),
                   PathFollowCritic(params().path_follow, goal_threshold_m=1.0)):
        data = critic_data(np.stack([on, off, slow]), controls, path=path)
        assert data.furthest_reached >= 20
        critic.score(data)
        assert data.costs[0] < data.costs[1], f"{critic.name}: off the path must cost more"
    data = critic_data(np.stack([on, slow]), controls[[0, 2]], path=path)
    PathFollowCritic(params().path_follow, goal_threshold_m=1.0).score(data)
    assert data.costs[0] < data.costs[1], "path_follow: progress must pay"


def test_prefer_forward_and_goal_terms():
    controls = np.zeros((2, 30, 2), np.float32)
    controls[1, :, 0] = -0.1
    data = critic_data(np.zeros((2, 30, 3)), controls)
    PreferForwardCritic(params().prefer_forward).score(data)
    assert data.costs[0] == 0 and math.isclose(data.costs[1], 7.0 * 0.1 * 30 * 0.05, rel_tol=1e-5)
    towards, away = line_traj(0.0, 0.5), line_traj(0.0, -0.5)
    ahead = np.array([[0.0, 0.0, 0.0], [0.4, 0.0, 0.0], [0.8, 0.0, 0.0]])
    # near: on; far with path ahead: the path critics' business; far with the path run out
    # (one point left, the robot past its end): on again, nothing else pulls to the goal
    for dist, path, active in ((0.8, ahead, True), (3.0, ahead, False), (3.0, ahead[-1:], True)):
        data = critic_data(np.stack([towards, away]), goal=(0.8, 0.0, 0.0), goal_distance=dist,
                           path=path)
        GoalCritic(params().goal).score(data)
        assert (data.costs[0] < data.costs[1]) if active else not data.costs.any(), (dist, len(path))
    turned = line_traj(0.0, 0.0, yaw=1.0)
    data = critic_data(np.stack([towards, turned]), goal=(0.8, 0.0, 0.0), goal_distance=0.5)
    GoalAngleCritic(params().goal_angle).score(data)
    assert data.costs[0] < data.costs[1]
    data = critic_data(np.stack([towards, turned]), goal=(0.8, 0.0, np.nan), goal_distance=0.5)
    GoalAngleCritic(params().goal_angle).score(data)
    assert not data.costs.any(), "a goal without a heading has no heading cost"


def test_a_critic_is_one_module_and_one_name_in_the_list(tmp_path):
    """Critics are found in their package and chosen by planner.critics: the optimizer scores
    the listed ones in the listed order, and a name that is no critic is refused naming it."""
    import pytest

    from dompi.config import ConfigError
    from services.planner.mppi.critics import CRITICS
    from services.planner.mppi.optimizer import Optimizer

    assert set(CRITICS) == {"constraint", "goal", "goal_angle", "path_align", "path_follow",
                            "path_angle", "prefer_forward", "obstacles", "dynamic_obstacles"}
    for name, cls in CRITICS.items():
        assert cls.name == name and dataclasses_is(cls.Params) and hasattr(params(), name)
    chosen = Optimizer(params(critics=["obstacles", "goal", "dynamic_obstacles"]), dynamic=True)
    assert [c.name for c in chosen.critics] == ["obstacles", "goal", "dynamic_obstacles"]
    plain = Optimizer(params(critics=["obstacles", "dynamic_obstacles"]), dynamic=False)
    assert [c.name for c in plain.critics] == ["obstacles"]            # no tracks, no dynamic critic
    with pytest.raises(ConfigError, match="planner.critics: 'nope' is not a critic"):
        params(critics=["goal", "nope"])


def dataclasses_is(cls) -> bool:
    import dataclasses

    return dataclasses.is_dataclass(cls)
