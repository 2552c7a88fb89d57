"""Pedestrians: circles that walk at a set speed along a heading or through waypoints.

Each may wait ``start_delay_s`` before walking, alternate walking and standing (``stop_and_go``)
and carry a velocity jitter drawn from the episode's pedestrian stream. ``blind`` people (the
default) walk their course whatever the robot does: the scenarios test the robot's avoidance, the
worst case. ``reactive`` ones follow the social force model (sim/social_force.py): they steer
round the robot, each other and the walls on the way to their waypoints.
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
    reactive: bool = False       # social force (sim/social_force.py) instead of a blind walk


WAYPOINT_REACHED_M = 0.4         # a reactive person heads for the next waypoint within this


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

    def step(self, t: float, dt: float, rng: np.random.Generator, robot=None,
             box_segments: list | None = None) -> None:
        """Advance from time t to t + dt. ``robot`` (x, y, θ, v, half_length, half_width) and
        ``box_segments`` (the edges of each static box) are what reactive people avoid."""
        if not self.specs:
            return
        jitter = rng.normal(size=(len(self.specs), 2))  # drawn every step: a fixed stream use
        reactive = np.array([s.reactive for s in self.specs])
        if reactive.any():
            self._social_step(t, dt, reactive, jitter, robot, box_segments or [])
        for i, spec in enumerate(self.specs):
            if spec.reactive:
                continue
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

    def _desired(self, i: int, spec: PedestrianSpec, t: float) -> np.ndarray:
        k = self._target[i]
        if not self._walking(spec, t) or k >= len(spec.waypoints):
            return np.zeros(2)
        to_go = spec.waypoints[k] - self.pos[i]
        dist = float(np.hypot(*to_go))
        last = k == len(spec.waypoints) - 1
        if dist < (0.1 if last else WAYPOINT_REACHED_M):
            self._target[i] = k + 1
            return self._desired(i, spec, t)
        return to_go / dist * spec.speed_mps * (min(1.0, dist / 0.5) if last else 1.0)

    def _social_step(self, t, dt, reactive, jitter, robot, box_segments) -> None:
        from .social_force import MAX_SPEED_FACTOR, accelerations

        desired = np.array([self._desired(i, s, t) if s.reactive else self.vel[i]
                            for i, s in enumerate(self.specs)])
        acc = accelerations(self.pos, self.vel, desired, box_segments, robot, active=reactive)
        for i, spec in enumerate(self.specs):
            if not spec.reactive:
                continue
            v = self.vel[i] + acc[i] * dt
            cap = MAX_SPEED_FACTOR * spec.speed_mps
            speed = float(np.hypot(*v))
            if speed > cap:
                v *= cap / speed
            self.vel[i] = v
            self.pos[i] += (v + spec.jitter_mps * jitter[i]) * dt

    def as_array(self) -> np.ndarray:
        """P×5 [x, y, vx, vy, radius], the SimTruth layout."""
        return np.column_stack([self.pos, self.vel, self.radius]).reshape(-1, 5)
