"""DynamicObstacles (the paper's DynamicObstaclesCritic, Eq. 8).

Each tracked obstacle i is predicted with constant velocity, p̂ᵢ(t) = pᵢ + vᵢ·t·Δt, and becomes a
circular forbidden zone of radius R = rᵢ + δ_padding. The robot at step t is its oriented
rectangle; the signed distance from the obstacle's centre to the rectangle's edge, minus R, below
zero is a spatio-temporal collision: J_dynamic = w_dyn · C_collision for that step.

The predictions (``data.obstacles``, M×T×2) and radii (``data.obstacle_radii``, M×T) are built by
:func:`predict`, where the two extensions live: the radius grown with the track's covariance over
the prediction time, and (here) a soft cost inside a safety band beyond R.

Beyond the paper, for the encounters it does not test (each off in the paper's form, ``do_mppi``):

- ``collision_until_end``: a rollout that meets a person is in collision from then on, so it
  costs the steps left, not the steps spent inside them. Counting steps inside makes the least-bad
  rollout, when all meet someone, the one that drives through them fastest; counting from first
  contact makes it the one that meets them last: away, slowly.
- ``contact_speed_steps``: and a contact at closing speed v costs that many steps more per m/s,
  so among late contacts the one standing or backing away is preferred to the one driving in;
  ``depth_steps`` more per 0.1 m of the deepest reach into a zone, so grazing the padding (a
  near miss of the body) beats being walked through.
- ``speed_scaled``: the radius grows with the track's uncertainty only over the time the rollout
  needs to stop from its speed at that step (reaction + v/decel), since it replans long before
  the rest (over the reaction alone for someone behind its motion, whom stopping does not take
  it away from); and the soft band shrinks with that speed, as an industrial protective field does,
  its cost with the square of it.
  Slowly, the robot may pass a standing person closer; fast, it keeps far.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from dompi.config import param
from dompi.msgs import Track

from .base import Critic


@dataclass(frozen=True)
class DynamicObstaclesParams:
    """The paper's DynamicObstaclesCritic, plus two switchable extensions measured in the bench."""

    enabled: bool = param(True)
    weight: float = param(10.0, ge=0.0)                # w_dyn
    padding_m: float = param(0.10, ge=0.0)             # δ_padding
    max_obstacles: int = param(16, ge=1)
    max_range_m: float = param(8.0, gt=0.0)            # ignore tracks farther than this
    confirmed_only: bool = param(True)
    # Extension 1: grow R with the track's uncertainty, R(t) = r + δ + n_σ·σ(t), where σ(t)² is the
    # position variance plus the velocity variance times the prediction time squared.
    covariance_growth: bool = param(False)
    covariance_sigmas: float = param(2.0, ge=0.0)
    max_growth_m: float = param(0.5, ge=0.0)
    # Extension 2: a soft cost inside a safety band beyond R, soft_weight × (band − gap)/band.
    safety_band_m: float = param(0.0, ge=0.0)
    soft_weight: float = param(20.0, ge=0.0)
    # Beyond the paper (critics/dynamic_obstacles.py): a contact costs the steps left, and more
    # the faster the rollout closes in; the growth and the band scale with the rollout's speed.
    collision_until_end: bool = param(False)
    contact_speed_steps: float = param(0.0, ge=0.0)   # extra steps of cost per m/s closing at contact
    depth_steps: float = param(0.0, ge=0.0)           # ... and per 0.1 m of the deepest reach into a zone
    speed_scaled: bool = param(False)
    reaction_s: float = param(0.3, ge=0.0)            # growth over reaction + v / stop_decel
    stop_decel_mps2: float = param(1.5, gt=0.0)
    band_full_speed_mps: float = param(0.8, gt=0.0)   # the band is whole at this speed,
    band_min_fraction: float = param(0.1, ge=0.0, le=1.0)  # and this share of it at rest
    standing_speed_mps: float = param(0.2, ge=0.0)    # speed_scaled: slower tracks stand: their
    standing_padding_m: float = param(0.05, ge=0.0)   #   padding, and no velocity growth


def _chosen(tracks: list[Track], robot_xy, params) -> list[Track]:
    chosen = [t for t in tracks if (t.confirmed or not params.confirmed_only)
              and math.hypot(t.x - robot_xy[0], t.y - robot_xy[1]) <= params.max_range_m]
    chosen.sort(key=lambda t: math.hypot(t.x - robot_xy[0], t.y - robot_xy[1]))
    return chosen[:params.max_obstacles]


def predictions(tracks: list[Track], robot_xy, lead_s: float, steps: int, dt: float, params) -> tuple:
    """:func:`predict` and :func:`growth` at once, as the planner wants them every cycle: the
    tracks chosen and their columns read once, not twice."""
    chosen = _chosen(tracks, robot_xy, params)
    cols = _columns(chosen) if chosen else None
    return (*_predicted(chosen, cols, lead_s, steps, dt, params),
            *_growth_of(chosen, cols, lead_s, steps, dt, params))


def growth(tracks: list[Track], robot_xy, lead_s: float, steps: int, dt: float, params) -> tuple:
    """What a speed-scaled radius needs, for the tracks :func:`predict` chose: M×3 (r + δ,
    position variance, velocity variance) and the prediction time of each step (T)."""
    chosen = _chosen(tracks, robot_xy, params)
    return _growth_of(chosen, _columns(chosen) if chosen else None, lead_s, steps, dt, params)


def _growth_of(chosen: list[Track], cols, lead_s: float, steps: int, dt: float, params) -> tuple:
    """:func:`growth` of tracks already chosen, their :func:`_columns` given (None for none)."""
    out = np.zeros((len(chosen), 3), dtype=np.float64)
    if chosen:
        r, vx, vy, cov = cols
        standing = np.hypot(vx, vy) < params.standing_speed_mps
        out[:, 0] = r + np.where(standing, params.standing_padding_m, params.padding_m)
        out[:, 1] = 0.5 * (cov[:, 0, 0] + cov[:, 1, 1])
        out[:, 2] = np.where(standing, 0.0, 0.5 * (cov[:, 2, 2] + cov[:, 3, 3]))
    return out, lead_s + dt * np.arange(1, steps + 1)


def _columns(chosen: list[Track]) -> tuple:
    """The tracks' radii, velocities and covariances (M×4×4) as arrays."""
    r = np.array([t.radius for t in chosen], dtype=np.float64)
    vx = np.array([t.vx for t in chosen], dtype=np.float64)
    vy = np.array([t.vy for t in chosen], dtype=np.float64)
    cov = np.array([np.asarray(t.covariance) for t in chosen])
    return r, vx, vy, cov


def predict(tracks: list[Track], robot_xy, lead_s: float, steps: int, dt: float, params) -> tuple:
    """Predicted centres (M×T×2) and forbidden radii (M×T) of the tracks that matter.

    ``lead_s`` is how old the tracks are now (their stamp to this cycle), so the prediction of
    step t is for lead_s + (t + 1)·Δt after the track was measured.
    """
    chosen = _chosen(tracks, robot_xy, params)
    return _predicted(chosen, _columns(chosen) if chosen else None, lead_s, steps, dt, params)


def _predicted(chosen: list[Track], cols, lead_s: float, steps: int, dt: float, params) -> tuple:
    """:func:`predict` of tracks already chosen, their :func:`_columns` given (None for none)."""
    M = len(chosen)
    centres = np.zeros((M, steps, 2), dtype=np.float32)
    radii = np.zeros((M, steps), dtype=np.float32)
    tau = lead_s + dt * np.arange(1, steps + 1)
    if not chosen:
        return centres, radii
    radius, vx, vy, cov = cols
    x = np.array([t.x for t in chosen], dtype=np.float64)[:, None]
    y = np.array([t.y for t in chosen], dtype=np.float64)[:, None]
    centres[:, :, 0] = x + vx[:, None] * tau
    centres[:, :, 1] = y + vy[:, None] * tau
    r = (radius + params.padding_m)[:, None]
    if params.covariance_growth:
        pos_var = 0.5 * (cov[:, 0, 0] + cov[:, 1, 1])[:, None]
        vel_var = 0.5 * (cov[:, 2, 2] + cov[:, 3, 3])[:, None]
        radii[:] = r + _grown(pos_var, vel_var, tau, params.covariance_sigmas, params.max_growth_m)
    else:
        radii[:] = r
    return centres, radii


def _grown(pos_var, vel_var, tau, sigmas: float, cap: float) -> np.ndarray:
    """Extension 1's growth of a radius after ``tau`` s: n_σ·σ(τ), σ² = position variance +
    velocity variance × τ², never more than ``cap``."""
    return np.minimum(sigmas * np.sqrt(np.maximum(pos_var + vel_var * tau**2, 0.0)), cap)


SLACK_M = 1e-6     # what the skip tests leave to rounding: they only skip who costs nothing
SPAN_STEPS = 10    # steps over which who a sample comes near is judged at once


@njit(cache=True)
def _spans(centres: np.ndarray, bound: np.ndarray, span: int) -> tuple[np.ndarray, np.ndarray]:
    """Per person and span of ``span`` steps: the box round their predicted centres (M×S×4:
    least and most x, then y) and their zone's bound over it (M×S)."""
    M, T = centres.shape[0], centres.shape[1]
    S = (T + span - 1) // span
    boxes = np.empty((M, S, 4))
    most = np.empty((M, S))
    for m in range(M):
        for i in range(S):
            x0, x1, y0, y1, b = np.inf, -np.inf, np.inf, -np.inf, -np.inf
            for t in range(i * span, min(T, (i + 1) * span)):
                x, y = np.float64(centres[m, t, 0]), np.float64(centres[m, t, 1])
                x0, x1, y0, y1 = min(x0, x), max(x1, x), min(y0, y), max(y1, y)
                b = max(b, bound[m, t])
            boxes[m, i, 0], boxes[m, i, 1], boxes[m, i, 2], boxes[m, i, 3] = x0, x1, y0, y1
            most[m, i] = b
    return boxes, most


@njit(parallel=True, cache=True)
def _score(traj, headings, controls, centres, radii, grow, taus, hl, hw, step_cost, band,
           soft_weight, until_end, contact_steps, speed_scaled, sigmas, max_growth, react_s,
           decel, full_speed, band_min, depth_steps, bound, boxes, most, span, costs):
    K, T = traj.shape[0], traj.shape[1]
    M = centres.shape[0]
    circ = math.hypot(hl, hw)
    nearby = np.empty((K, M), dtype=np.int64)   # per sample, who it may come near this span
    for k in prange(K):
        s = 0.0
        contact = False
        deepest = 0.0
        near = nearby[k]
        n_near = 0
        for t in range(T):
            if t % span == 0:
                # who the sample may come near over the next span: anyone whose box of centres
                # is further from the sample's box than their zone's bound, the body and the
                # span's widest band reaches is skipped at each of its steps below
                x0, x1, y0, y1, fastest = np.inf, -np.inf, np.inf, -np.inf, 0.0
                for u in range(t, min(t + span, T)):
                    x0, x1 = min(x0, traj[k, u, 0]), max(x1, traj[k, u, 0])
                    y0, y1 = min(y0, traj[k, u, 1]), max(y1, traj[k, u, 1])
                    fastest = max(fastest, abs(controls[k, u, 0]))
                widest = band * max(band_min, min(1.0, fastest / full_speed)) if speed_scaled else band
                n_near = 0
                i = t // span
                for m in range(M):
                    gx = max(x0 - boxes[m, i, 1], boxes[m, i, 0] - x1, 0.0)
                    gy = max(y0 - boxes[m, i, 3], boxes[m, i, 2] - y1, 0.0)
                    reach = most[m, i] + circ + widest + SLACK_M
                    if gx * gx + gy * gy <= reach * reach:
                        near[n_near] = m
                        n_near += 1
            if n_near == 0:
                continue     # nobody near: no contact, no band, nothing to add
            x, y = traj[k, t, 0], traj[k, t, 1]
            c, sn = headings[k, t, 0], headings[k, t, 1]
            v = controls[k, t, 0]
            band_t = band
            soft_scale = 1.0
            if speed_scaled:
                soft_scale = max(band_min, min(1.0, abs(v) / full_speed))
                band_t = band * soft_scale
                soft_scale *= soft_scale   # the cost as the square: harm grows with v²
            hit = -1
            soft = 0.0
            for j in range(n_near):
                m = near[j]
                ox, oy = centres[m, t, 0], centres[m, t, 1]
                dx, dy = ox - x, oy - y
                if speed_scaled:
                    # no zone grows past its ``bound``: someone beyond that reach is skipped
                    # before the square root that sizes their zone (most are, most steps)
                    far = bound[m, t] + circ + band_t
                    if abs(dx) > far or abs(dy) > far or dx * dx + dy * dy > far * far:
                        continue
                lx = c * dx + sn * dy
                R = radii[m, t]
                if speed_scaled:
                    # stopping shrinks the uncertainty only of someone the motion heads towards:
                    # driving on from one behind is no longer exposed to them than standing
                    tau_e = min(taus[t], react_s + (abs(v) if v * lx > 0.0 else 0.0) / decel)
                    R = grow[m, 0] + min(sigmas * math.sqrt(max(grow[m, 1] + grow[m, 2] * tau_e * tau_e, 0.0)),
                                         max_growth)
                reach = R + circ + band_t
                if abs(dx) > reach or abs(dy) > reach:
                    continue
                # further than the body's circumcircle from the band's edge: beyond it
                if dx * dx + dy * dy > (reach + SLACK_M) ** 2:
                    continue
                # signed distance from the obstacle centre to the rectangle's edge
                ly = -sn * dx + c * dy
                qx, qy = abs(lx) - hl, abs(ly) - hw
                if qx > 0.0 and qy > 0.0:
                    # off a corner: the length, unless it is beyond the band anyway
                    if qx * qx + qy * qy > (R + band_t + SLACK_M) ** 2:
                        continue
                    outside = math.hypot(qx, qy)
                else:
                    outside = max(qx, qy, 0.0)    # along a side: the one length, exactly
                inside = min(max(qx, qy), 0.0)
                gap = outside + inside - R
                if gap < 0.0:
                    deepest = max(deepest, -gap)
                    if hit < 0:
                        hit = m
                    if not until_end:
                        break
                if gap < band_t:
                    soft = max(soft, (band_t - gap) / band_t)
            if hit >= 0:
                if not until_end:
                    s += step_cost
                    continue
                if not contact:
                    # in collision from here to the horizon, and the faster in, the worse
                    contact = True
                    dx, dy = centres[hit, t, 0] - x, centres[hit, t, 1] - y
                    norm = max(math.hypot(dx, dy), 1e-6)
                    closing = max(v * (c * dx + sn * dy) / norm, 0.0)
                    s += step_cost * ((T - t) + contact_steps * closing)
                continue
            if not contact and soft > 0.0:
                s += soft_weight * soft_scale * soft / T
        # and the deeper into someone's zone, the worse: grazing the padding is not a collision
        s += step_cost * depth_steps * deepest / 0.1
        costs[k] += s


class DynamicObstaclesCritic(Critic):
    name = "dynamic_obstacles"
    Params = DynamicObstaclesParams

    dynamic = True

    def __init__(self, params, planner=None, collision_cost: float | None = None):
        super().__init__(params)
        self.collision_cost = collision_cost if collision_cost is not None \
            else planner.optimizer.collision_cost

    def score(self, data) -> None:
        if data.obstacles.shape[0] == 0:
            return
        p = self.p
        scaled = p.speed_scaled and data.obstacle_growth is not None
        grow = data.obstacle_growth if scaled else np.zeros((data.obstacles.shape[0], 3))
        taus = data.obstacle_tau if scaled else np.zeros(data.obstacles.shape[1])
        bound = self._bound(data, grow, taus, scaled)
        _score(data.trajectories, data.headings, data.controls, data.obstacles, data.obstacle_radii,
               grow, taus, data.half_length, data.half_width, p.weight * self.collision_cost,
               p.safety_band_m, p.soft_weight, p.collision_until_end, p.contact_speed_steps,
               scaled, p.covariance_sigmas if p.covariance_growth else 0.0, p.max_growth_m,
               p.reaction_s, p.stop_decel_mps2, p.band_full_speed_mps, p.band_min_fraction,
               p.depth_steps if p.collision_until_end else 0.0,
               bound, *_spans(data.obstacles, bound, SPAN_STEPS), SPAN_STEPS, data.costs)

    def _bound(self, data, grow, taus, scaled) -> np.ndarray:
        """Per person and step (M×T), the most their zone's radius is: a speed-scaled zone
        grows over the time the fastest sample needs to stop, never past max_growth; what the
        kernel sizes zones to is never more, so who is beyond it is skipped before sizing."""
        p = self.p
        if not scaled:
            return data.obstacle_radii.astype(np.float64) + SLACK_M
        fastest = float(np.abs(data.controls[..., 0]).max()) if data.controls.size else 0.0
        tau = np.minimum(taus, p.reaction_s + fastest / p.stop_decel_mps2)
        sigmas = p.covariance_sigmas if p.covariance_growth else 0.0
        return grow[:, 0, None] + _grown(grow[:, 1, None], np.maximum(grow[:, 2, None], 0.0), tau[None],
                                          sigmas, p.max_growth_m) + SLACK_M
