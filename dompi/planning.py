"""The one small interface every local planner implements, in the bench and in the service.

A planner gets an :class:`Observation` each control step and returns a :class:`Command`. It owns
no clock and no I/O: the lockstep bench, the tests and the planner service's Zenoh shell all drive
it the same way. ``reset`` hands it its own random stream, so a seeded episode is repeatable.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .grid import OccupancyGrid
from .msgs import Goal, Scan, Track


@dataclass(frozen=True)
class Footprint:
    """The robot body as an oriented rectangle about its rotation centre, metres."""

    length: float = 0.60
    width: float = 0.50

    @property
    def half_length(self) -> float:
        return self.length / 2

    @property
    def half_width(self) -> float:
        return self.width / 2

    @property
    def inscribed_radius(self) -> float:
        return min(self.half_length, self.half_width)

    @property
    def circumscribed_radius(self) -> float:
        return float(np.hypot(self.half_length, self.half_width))


@dataclass
class Observation:
    """What a planner knows at one control step (all in the ``odom`` frame unless noted).

    ``scan`` is the latest revolution in the robot frame, taken at ``scan_pose``; ``tracks`` the
    latest tracker output (or ground truth, in the bench with ``--tracks truth``); ``path`` the
    N×3 reference path; ``static_map`` the static occupancy grid when one is known.
    """

    t: float
    pose: np.ndarray                  # x, y, theta
    velocity: np.ndarray              # measured v (m/s), w (rad/s)
    goal: Goal
    path: np.ndarray
    footprint: Footprint
    scan: Scan | None = None
    scan_pose: np.ndarray | None = None
    tracks: list[Track] = field(default_factory=list)
    static_map: OccupancyGrid | None = None


@dataclass
class Command:
    """A body-frame velocity command; ``info`` carries what the planner wants logged."""

    v: float
    w: float
    info: dict = field(default_factory=dict)


class Planner(Protocol):
    name: str

    def reset(self, rng: np.random.Generator) -> None:
        """Start a new episode with this random stream (planners without noise may ignore it)."""

    def plan(self, obs: Observation) -> Command:
        """The command for this step."""
