"""The one small interface every local planner implements, in the bench and in the service.

A planner gets an :class:`Observation` each control step and returns a :class:`Command`. It owns
no clock and no I/O: the lockstep bench, the tests and the planner service's Zenoh shell all drive
it the same way. ``reset`` hands it its own random stream, so a seeded episode is repeatable.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Protocol

import numpy as np

from .config import FootprintParams
from .grid import OccupancyGrid
from .msgs import Goal, Scan, Track


@dataclass(frozen=True)
class Footprint:
    """The robot body as an oriented rectangle about its rotation centre, metres; the defaults
    are ``robot.footprint``'s (dompi.config.FootprintParams), where it is configured."""

    length: float = FootprintParams.length_m
    width: float = FootprintParams.width_m

    @classmethod
    def of(cls, params: FootprintParams) -> "Footprint":
        return cls(params.length_m, params.width_m)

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


class Status(str, Enum):
    """What a planner says it is doing: the head of ``LocalPlan.status`` (and of a Command's
    ``info["status"]``), a detail after it (``blocked: no progress for 10 s``). On the wire it
    stays text; readers take it apart with :meth:`of`, never by matching strings of their own."""

    OK = "ok"
    EVADING = "evading"                      # every sample would collide: the least bad one
    ALL_SAMPLES_COLLIDE = "all samples collide"   # stopped
    GOAL_REACHED = "goal reached"
    BLOCKED = "blocked"                      # no progress, or the path shut by structure
    IDLE = "idle"                            # no goal
    GOAL_REFUSED = "goal refused"            # e.g. a frame the planner does not support
    STALE = "stale"                          # an input too old to plan on
    WAITING = "waiting"                      # an input not seen yet

    def says(self, detail: str | None = None) -> str:
        """The status text: the head, then ``: detail`` if there is one."""
        return self.value if not detail else f"{self.value}: {detail}"

    @classmethod
    def of(cls, text: str) -> "Status | None":
        """The status a text starts with (the longest head that fits), or None."""
        for s in _LONGEST_FIRST:
            if text == s.value or text.startswith(s.value + ":") or text.startswith(s.value + " "):
                return s
        return None


_LONGEST_FIRST = sorted(Status, key=lambda s: -len(s.value))   # "goal reached" before "goal"…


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
