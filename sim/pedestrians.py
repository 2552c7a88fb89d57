"""Pedestrians: circles that walk at a set speed along a heading or through waypoints.

Each may wait ``start_delay_s`` before walking, alternate walking and standing (``stop_and_go``)
and carry a velocity jitter drawn from the episode's pedestrian stream. They do not react to the
robot: the scenarios test the robot's avoidance, not a crowd model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PedestrianSpec:
    id: int
    waypoints: np.ndarray        # K×2; the first is the start. Two points = a straight walk.
    speed_mps: float
    radius_m: float = 0.3
    start_delay_s: float = 0.0
    walk_s: float | None = None  # stop and go: walk this long,
    stop_s: float | None = None  # then stand this long, repeatedly
    jitter_mps: float = 0.0


class Crowd:
    """Positions and velocities of every pedestrian, advanced one step at a time."""

    def __init__(self, specs: list[PedestrianSpec]):
        self.specs = specs
        self.ids = np.array([s.id for s in specs], dtype=np.int64)
        self.radius = np.array([s.radius_m for s in specs], dtype=np.float64)
        self.pos = np.array([s.waypoints[0] for s in specs], dtype=np.float64).reshape(-1, 2)
        self.vel = np.zeros_like(self.pos)
        self._target = np.ones(len(specs), dtype=np.int64)  # index of the next waypoint

    def __len__(self) -> int:
        return len(self.specs)

    def _walking(self, spec: PedestrianSpec, t: float) -> bool:
        if t < spec.start_delay_s:
            return False
        if spec.walk_s is None or spec.stop_s is None:
            return True
        phase = (t - spec.start_delay_s) % (spec.walk_s + spec.stop_s)
        return phase < spec.walk_s

    def step(self, t: float, dt: float, rng: np.random.Generator) -> None:
        """Advance from time t to t + dt."""
        if not self.specs:
            return
        jitter = rng.normal(size=(len(self.specs), 2))  # drawn every step: a fixed stream use
        for i, spec in enumerate(self.specs):
            k = self._target[i]
            if not self._walking(spec, t) or k >= len(spec.waypoints):
                self.vel[i] = 0.0
                continue
            to_go = spec.waypoints[k] - self.pos[i]
            dist = float(np.hypot(*to_go))
            step_len = spec.speed_mps * dt
            if dist <= step_len:
                self.vel[i] = to_go / dt
                self._target[i] = k + 1
            else:
                self.vel[i] = to_go / dist * spec.speed_mps
            self.vel[i] += spec.jitter_mps * jitter[i]
            self.pos[i] += self.vel[i] * dt

    def as_array(self) -> np.ndarray:
        """P×5 [x, y, vx, vy, radius], the SimTruth layout."""
        return np.column_stack([self.pos, self.vel, self.radius]).reshape(-1, 5)
