"""What one optimizer cycle plans in (``Optimizer.cycle``): the robot, its goal and path, the
static world and the people's predicted corridors. The critics read it as part of their
``CriticData``, so each of these is declared once."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dompi.planning import Footprint


@dataclass
class Scene:
    """What one cycle plans in: where the robot is and how it moves, where it goes, the static
    world and the people's predicted corridors."""

    state: np.ndarray              # x, y, θ now (float64)
    velocity: np.ndarray           # measured v, ω
    path: np.ndarray               # N×3 float32, the path window starting near the robot
    goal: np.ndarray               # x, y, θ (θ NaN: any heading)
    goal_distance: float           # from the robot now
    costmap_distance: np.ndarray   # metres to the nearest lethal cell, float32
    costmap_origin: tuple
    costmap_resolution: float
    footprint: Footprint
    obstacles: np.ndarray          # M×T×2 float32 predicted centres
    obstacle_radii: np.ndarray     # M×T float32 forbidden radius per step
    obstacle_growth: np.ndarray | None = None   # M×3 r + δ, position and velocity variance
    obstacle_tau: np.ndarray | None = None      # T prediction time of each step, s
    v_cap: float | None = None     # this cycle's top speed (the lane's pace), else the limit

    def __post_init__(self):
        self.state = np.asarray(self.state, dtype=np.float64)
        self.velocity = np.asarray(self.velocity)
