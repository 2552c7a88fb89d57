"""Small builders shared by the planner tests."""

from __future__ import annotations

import dataclasses

import numpy as np

from dompi.config import parse_section
from dompi.planning import Footprint
from services.planner.mppi.critic_data import CriticData
from services.planner.params import PlannerParams


def params(**sections) -> PlannerParams:
    """PlannerParams with sections overridden, e.g. params(optimizer={"samples": 8})."""
    return parse_section(PlannerParams, sections, "planner", "test")


def critic_data(traj: np.ndarray, controls: np.ndarray | None = None, *, path=None, goal=(10.0, 0.0, np.nan),
                goal_distance=10.0, field=None, origin=(-4.0, -4.0), res=0.05,
                obstacles=None, radii=None, footprint=Footprint()) -> CriticData:
    traj = np.asarray(traj, dtype=np.float32)
    K, T = traj.shape[:2]
    if controls is None:
        controls = np.zeros((K, T, 2), np.float32)
    headings = np.stack([np.cos(traj[..., 2]), np.sin(traj[..., 2])], axis=-1).astype(np.float32)
    return CriticData(
        state=np.array([0.0, 0.0, 0.0]), velocity=np.zeros(2), trajectories=traj,
        headings=headings, controls=np.asarray(controls, np.float32), dt=0.05,
        path=np.zeros((0, 3), np.float32) if path is None else np.asarray(path, np.float32),
        goal=np.asarray(goal, dtype=np.float64), goal_distance=goal_distance,
        costmap_distance=np.full((160, 160), 100.0, np.float32) if field is None else field,
        costmap_origin=origin, costmap_resolution=res, footprint=footprint,
        obstacles=np.zeros((0, T, 2), np.float32) if obstacles is None else np.asarray(obstacles, np.float32),
        obstacle_radii=np.zeros((0, T), np.float32) if radii is None else np.asarray(radii, np.float32),
        costs=np.zeros(K, np.float64), collision_cost=100000.0)


def replace(p, **kw):
    return dataclasses.replace(p, **kw)
