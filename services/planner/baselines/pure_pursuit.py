"""Pure pursuit: steer along a circular arc to a look-ahead point on the reference path.

The reference controller of the bench: it sees no obstacles at all, so its results measure the
harness and the scenarios, not avoidance. Coulter, "Implementation of the Pure Pursuit Path
Tracking Algorithm" (CMU-RI-TR-92-01): curvature κ = 2·sin(α)/L_d, with α the bearing of the
look-ahead point in the robot frame and L_d its distance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dompi.config import param
from dompi.planning import Command, Observation, Status


@dataclass(frozen=True)
class PurePursuitParams:
    lookahead_m: float = param(0.8, gt=0.0)
    max_speed_mps: float = param(0.8, gt=0.0)
    max_yaw_rate_rps: float = param(1.0, gt=0.0)
    slow_down_radius_m: float = param(1.0, gt=0.0)   # ramp the speed down inside this of the goal
    turn_in_place_rad: float = param(1.2, gt=0.0)    # rotate first when the target is this far off


class PurePursuit:
    name = "pure_pursuit"

    def __init__(self, params: PurePursuitParams | None = None):
        self.p = params or PurePursuitParams()
        self._progress = 0  # index of the nearest path point so far: never look backwards

    def reset(self, rng: np.random.Generator) -> None:
        self._progress = 0

    def plan(self, obs: Observation) -> Command:
        x, y, theta = obs.pose
        dist_goal = math.hypot(obs.goal.x - x, obs.goal.y - y)
        if dist_goal <= obs.goal.tolerance:
            return Command(0.0, 0.0, {"status": Status.GOAL_REACHED.value})
        path = obs.path[:, :2] if len(obs.path) else np.array([[obs.goal.x, obs.goal.y]])
        d = np.hypot(path[self._progress:, 0] - x, path[self._progress:, 1] - y)
        self._progress += int(np.argmin(d))
        ahead = np.hypot(path[self._progress:, 0] - x, path[self._progress:, 1] - y)
        beyond = np.nonzero(ahead >= self.p.lookahead_m)[0]
        tx, ty = path[self._progress + beyond[0]] if len(beyond) else path[-1]
        alpha = math.atan2(ty - y, tx - x) - theta
        alpha = math.atan2(math.sin(alpha), math.cos(alpha))
        if abs(alpha) > self.p.turn_in_place_rad:
            w = math.copysign(self.p.max_yaw_rate_rps, alpha)
            return Command(0.0, w, {"status": "turning"})
        v = self.p.max_speed_mps * min(1.0, dist_goal / self.p.slow_down_radius_m + 0.2)
        lookahead = max(math.hypot(tx - x, ty - y), 1e-6)
        w = v * 2.0 * math.sin(alpha) / lookahead
        if abs(w) > self.p.max_yaw_rate_rps:  # keep the arc, slow down along it
            v *= self.p.max_yaw_rate_rps / abs(w)
            w = math.copysign(self.p.max_yaw_rate_rps, w)
        return Command(v, w, {"status": "tracking"})
