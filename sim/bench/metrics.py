"""Per-episode metrics, each defined where it is computed (and in sim/README.md).

- success: the robot centre came within the goal tolerance before the timeout, with no collision.
- collision: the footprint rectangle overlapped a pedestrian's circle or a static obstacle
  (exact intersection); the episode ends there.
- collision_kind: whose fault a contact with a person is. ``active`` when, at contact, the point
  of the footprint nearest the person moved towards them faster than 0.1 m/s (the robot drove
  into them); ``passive`` when it stood, crept or moved away and was walked into; ``static``
  for a static obstacle; None without a collision. contact_speed_mps is that speed.
- safety: with the safety layer on, the share of control steps it passed (clear), capped
  (slowdown), scaled (approach) or stopped (stop, no_scan), and the number of times it went from
  clear to limiting (how often it intervened).
- frozen_s: time the robot stood still (|v| < 0.05 m/s, |ω| < 0.1 rad/s) in stops longer than
  2 s, counted after those 2 s, while a passage it fits through was open (passage.py); the
  freezing robot. Checked every 0.25 s of such a stop.
- time_to_goal_s: sim time at success (None otherwise).
- path_length_m: distance the robot centre travelled.
- ate_m: mean over control steps of the distance from the robot centre to the reference path
  (the polyline, not its vertices).
- min_ped_gap_m: smallest distance from the edge of the footprint to the edge of any pedestrian
  over the episode (negative when they overlapped); min_ped_center_m the same centre to centre.
  None when the scenario has no pedestrians.
- min_static_clearance_m: smallest distance from the footprint to any static obstacle.
- first_sight_s: time of the first scan in which a pedestrian is visible (a beam returns from it).
- response_time_s: from first_sight_s to the first command that differs from the counterfactual's
  (same episode and seed, no pedestrians) by more than 0.05 m/s or 0.1 rad/s; None when nobody
  was seen or the commands never differed within the counterfactual horizon.
- planner ms per step (mean, p99): wall-clock time of planner.plan, under "timing" with the other
  machine-dependent numbers; everything outside "timing" is identical for the same seed.
"""

from __future__ import annotations

import numpy as np

from ..scenario import Episode
from .passage import PassageCheck
from .result import EpisodeResult

STILL_MPS, STILL_RPS = 0.05, 0.1   # slower than this the robot stands
FROZEN_AFTER_S = 2.0               # a stop longer than this may be freezing
FROZEN_CHECK_S = 0.25


def polyline_distance(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance from each point (N×2) to the polyline (M×2)."""
    if len(polyline) == 1:
        return np.hypot(*(points - polyline[0]).T)
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    denom = np.maximum((ab * ab).sum(1), 1e-12)
    out = np.full(len(points), np.inf)
    for start in range(0, len(points), 256):  # bounded memory for long episodes
        p = points[start:start + 256, None, :]
        t = np.clip(((p - a) * ab).sum(-1) / denom, 0.0, 1.0)
        d = p - (a + t[..., None] * ab)
        out[start:start + 256] = np.hypot(d[..., 0], d[..., 1]).min(1)
    return out


class Recorder:
    """Collects what the metrics need, step by step, and turns it into the episode's record."""

    def __init__(self, episode: Episode, record_pedestrians: bool):
        self.episode = episode
        self.record_pedestrians = record_pedestrians
        self.states: list[tuple] = []      # t, x, y, theta, v, w, cmd_v, cmd_w
        self.safety: dict[str, int] = {}
        self.interventions = 0
        self._limiting = False
        self.min_gap = np.inf
        self.min_center = np.inf
        self.min_static = np.inf
        self.peds: list[np.ndarray] = []
        self.frozen_s = 0.0
        self._still_since = None
        self._next_check = 0.0
        self._passage: PassageCheck | None = None

    def _frozen(self, world) -> None:
        r = world.robot
        if abs(r.v) >= STILL_MPS or abs(r.w) >= STILL_RPS:
            self._still_since = None
            return
        if self._still_since is None:
            self._still_since, self._next_check = world.t, world.t + FROZEN_AFTER_S
        if world.t + 1e-9 < self._next_check or not len(world.crowd):
            return
        self._next_check = world.t + FROZEN_CHECK_S
        if self._passage is None:
            self._passage = PassageCheck(self.episode.static, world.footprint.half_width)
        people = np.column_stack([world.crowd.pos, world.crowd.radius])
        if self._passage.open((r.x, r.y), self.episode.goal[:2], people):
            self.frozen_s += FROZEN_CHECK_S

    def step(self, world, cmd, decision=None) -> None:
        if decision is not None:
            self.safety[decision.action] = self.safety.get(decision.action, 0) + 1
            if decision.limited and not self._limiting:
                self.interventions += 1
            self._limiting = decision.limited
        r = world.robot
        self._frozen(world)
        self.states.append((world.t, r.x, r.y, r.theta, r.v, r.w, cmd.v, cmd.w))
        if self.record_pedestrians:
            self.peds.append(world.crowd.as_array().copy())

    def after_step(self, world) -> None:
        if world.ped_gaps.size:
            self.min_gap = min(self.min_gap, float(world.ped_gaps.min()))
            centers = np.hypot(world.crowd.pos[:, 0] - world.robot.x, world.crowd.pos[:, 1] - world.robot.y)
            self.min_center = min(self.min_center, float(centers.min()))
        self.min_static = min(self.min_static, world.static_clearance)

    def finish(self, outcome: str, world, first_sight_s, response_s) -> EpisodeResult:
        s = np.array(self.states)
        xy = s[:, 1:3]
        final = np.array([world.robot.x, world.robot.y])
        travelled = np.vstack([xy, final])
        has_peds = len(world.crowd) > 0
        return EpisodeResult(
            scenario=self.episode.name,
            seed=self.episode.seed,
            outcome=outcome,
            success=outcome == "success",
            collision=outcome == "collision",
            collided_with=world.collided_with or None,
            collision_kind=collision_kind(world) if outcome == "collision" else None,
            contact_speed_mps=world.contact_speed if outcome == "collision" else None,
            safety=self._safety_summary(len(s)),
            frozen_s=round(self.frozen_s, 3),
            time_to_goal_s=round(world.t, 6) if outcome == "success" else None,
            sim_time_s=round(world.t, 6),
            steps=len(s),
            path_length_m=float(np.hypot(*np.diff(travelled, axis=0).T).sum()),
            ate_m=float(polyline_distance(xy, self.episode.route[:, :2]).mean()),
            min_ped_gap_m=float(self.min_gap) if has_peds else None,
            min_ped_center_m=float(self.min_center) if has_peds else None,
            min_static_clearance_m=float(self.min_static) if np.isfinite(self.min_static) else None,
            first_sight_s=None if first_sight_s is None else round(first_sight_s, 6),
            response_time_s=None if response_s is None else round(response_s, 6),
            trajectory=s,
            pedestrian_tracks=np.array(self.peds) if self.peds else None,
        )

    def _safety_summary(self, steps: int) -> dict | None:
        if not self.safety:
            return None
        share = {k: round(100.0 * n / max(steps, 1), 3) for k, n in sorted(self.safety.items())}
        return {"pct": share, "interventions": self.interventions}



def collision_kind(world) -> str:
    """``active``, ``passive`` or ``static`` for the world's first contact (see World.contact_kind)."""
    return world.contact_kind()
