"""Could any robot have avoided this contact? A search with the people's whole future known.

A blind person walks their course whatever the robot does, so their future is known exactly
from the episode (the same pedestrian stream the run used). From the robot's start, at rest,
this searches the robot's reachable states in time layers: every ``SEGMENT_S`` each state
branches on the accelerations {-a, 0, +a} × {-α, 0, +α} at the chassis' own limits (not the
planner's tighter ones, and without the motors' lag: a stronger robot than ours), integrated at
the control step and dropped when its body touches a person or a static obstacle. Each layer is
thinned on a grid of (x, y, θ, v, ω) that coarsens until at most ``max_states`` are left.

It is a judge of the encounter, not a planner: it knows what no robot can know. ``avoidable``
means it found a contact-free trajectory to ``horizon`` (verified with the world's exact
geometry, step by step); ``unavoidable`` means every state it kept was touched first. The search
is thinned, so an ``unavoidable`` verdict is "none found among the states kept", not a proof;
the collision test in the search is a little generous to the robot (the static map is sampled
on a 2 cm grid, a person is tested exactly), which leans that verdict towards ``avoidable``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dompi.geometry import rect_circle_distance, rect_point_signed_distance
from dompi.planning import Footprint

from ..pedestrians import Crowd
from ..robot import RobotParams
from ..scenario import Episode

SEGMENT_S = 0.2          # a branch holds its accelerations this long
SDF_RESOLUTION_M = 0.02  # the static map's signed distance, sampled
PERIMETER_STEP_M = 0.05  # the body's outline, tested at points this far apart
MAX_STATES = 12_000
RETRY_MARGIN_M = 0.02   # the second search keeps this far from everything
AFTER_CONTACT_S = 3.0    # the search must stay clear this long past the contact it judges


@dataclass
class Verdict:
    avoidable: bool | None     # None: a trajectory was found that the exact check refused
    horizon_s: float
    cleared_s: float           # how far in time the search kept a state
    states: int                # states expanded in all
    trajectory: np.ndarray | None = None   # t, x, y, θ, v, ω of the escape, when one was found

    def to_dict(self) -> dict:
        return {"avoidable": self.avoidable, "horizon_s": round(self.horizon_s, 3),
                "cleared_s": round(self.cleared_s, 3), "states": self.states}


def people_future(episode: Episode, ped_rng: np.random.Generator, dt: float, steps: int):
    """Positions (steps + 1, n, 2) and radii of the episode's people, walked without a robot."""
    crowd = Crowd(episode.pedestrians)
    out = np.empty((steps + 1, len(crowd), 2))
    out[0] = crowd.pos
    for k in range(steps):
        crowd.step(k * dt, dt, ped_rng)
        out[k + 1] = crowd.pos
    return out, crowd.radius.copy()


class _StaticField:
    """The static obstacles' signed distance on a fine grid, looked up at the nearest sample."""

    def __init__(self, episode: Episode):
        xmin, ymin, xmax, ymax = episode.static.bounds
        self.x0, self.y0, self.res = xmin, ymin, SDF_RESOLUTION_M
        xs = np.arange(xmin, xmax + self.res, self.res)
        ys = np.arange(ymin, ymax + self.res, self.res)
        gx, gy = np.meshgrid(xs, ys)
        sdf = np.full(gx.shape, np.inf)
        for b in episode.static.boxes:
            sdf = np.minimum(sdf, rect_point_signed_distance(gx, gy, b.cx, b.cy, b.yaw,
                                                              b.length / 2, b.width / 2))
        for c in episode.static.circles:
            sdf = np.minimum(sdf, np.hypot(gx - c.cx, gy - c.cy) - c.radius)
        self.sdf = sdf

    def at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        i = np.rint((y - self.y0) / self.res).astype(np.int64)
        j = np.rint((x - self.x0) / self.res).astype(np.int64)
        inside = (i >= 0) & (i < self.sdf.shape[0]) & (j >= 0) & (j < self.sdf.shape[1])
        out = np.full(x.shape, -1.0)          # off the map counts as inside an obstacle
        out[inside] = self.sdf[i[inside], j[inside]]
        return out


def _outline(fp: Footprint) -> np.ndarray:
    """Points on the body's outline, body frame."""
    hl, hw = fp.half_length, fp.half_width
    nx = max(2, int(math.ceil(2 * hl / PERIMETER_STEP_M)) + 1)
    ny = max(2, int(math.ceil(2 * hw / PERIMETER_STEP_M)) + 1)
    xs, ys = np.linspace(-hl, hl, nx), np.linspace(-hw, hw, ny)
    pts = [np.c_[xs, np.full(nx, hw)], np.c_[xs, np.full(nx, -hw)],
           np.c_[np.full(ny, hl), ys], np.c_[np.full(ny, -hl), ys]]
    return np.unique(np.round(np.vstack(pts), 6), axis=0)


def _thin(states: np.ndarray, max_states: int) -> np.ndarray:
    """Indices of one state per grid cell; the grid coarsens until at most max_states are left."""
    q = np.array([0.04, 0.04, 0.08, 0.1, 0.2])
    while True:
        cells = np.floor(states / q).astype(np.int64)
        cells -= cells.min(axis=0)
        key = np.zeros(len(states), dtype=np.int64)
        for col in cells.T:                     # one integer per cell: mixed radix
            key = key * (int(col.max()) + 1) + col
        _, first = np.unique(key, return_index=True)
        if len(first) <= max_states:
            return np.sort(first)
        q = q * np.array([1.3, 1.3, 1.3, 1.0, 1.0])


def search(episode: Episode, ped_rng: np.random.Generator, horizon_s: float, dt: float,
           robot: RobotParams | None = None, max_states: int = MAX_STATES) -> Verdict:
    """Look for a trajectory from the start, at rest, that touches nobody and nothing until
    ``horizon_s`` (see the module's docstring for what the verdict means). One that the exact
    test refuses (the search's static map is sampled) is looked for again, with a margin."""
    state = ped_rng.bit_generator.state
    verdict = _search(episode, ped_rng, horizon_s, dt, robot or RobotParams(), max_states, 0.0)
    if verdict.avoidable is None:
        ped_rng.bit_generator.state = state
        verdict = _search(episode, ped_rng, horizon_s, dt, robot or RobotParams(), max_states,
                          RETRY_MARGIN_M)
        if verdict.avoidable is False:      # only the margin made it impossible: undecided
            verdict.avoidable = None
    return verdict


def _search(episode, ped_rng, horizon_s, dt, robot, max_states, margin) -> Verdict:
    fp = Footprint(robot.length_m, robot.width_m)
    sub = max(1, round(SEGMENT_S / dt))
    layers = int(math.ceil(horizon_s / (sub * dt)))
    future, radii = people_future(episode, ped_rng, dt, layers * sub)
    field = _StaticField(episode)
    outline = _outline(fp)
    accel = np.array([[a, b] for a in (-1, 0, 1) for b in (-1, 0, 1)], dtype=np.float64)
    accel *= [robot.max_accel_mps2, robot.max_yaw_accel_rps2]

    x, y, th = episode.start
    states = np.array([[x, y, th, 0.0, 0.0]])
    parents: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []   # per layer: parent, control, states
    expanded, cleared = 0, 0.0
    for layer in range(layers):
        n = len(states)
        s = np.repeat(states, len(accel), axis=0)
        a = np.tile(accel, (n, 1))
        parent = np.repeat(np.arange(n), len(accel))
        alive = np.ones(len(s), dtype=bool)
        for k in range(sub):
            step = layer * sub + k + 1
            v0, w0 = s[:, 3].copy(), s[:, 4].copy()
            s[:, 3] = np.clip(v0 + a[:, 0] * dt, robot.min_speed_mps, robot.max_speed_mps)
            s[:, 4] = np.clip(w0 + a[:, 1] * dt, -robot.max_yaw_rate_rps, robot.max_yaw_rate_rps)
            vm, wm = 0.5 * (v0 + s[:, 3]), 0.5 * (w0 + s[:, 4])
            heading = s[:, 2] + 0.5 * wm * dt
            s[:, 0] += vm * np.cos(heading) * dt
            s[:, 1] += vm * np.sin(heading) * dt
            s[:, 2] += wm * dt
            alive &= _clear(s, future[step], radii, fp, field, outline, margin)
        expanded += len(s)
        s, a, parent = s[alive], a[alive], parent[alive]
        if not len(s):
            return Verdict(False, horizon_s, cleared, expanded)
        keep = _thin(s, max_states)
        states = s[keep]
        parents.append((parent[keep], a[keep], states))
        cleared = (layer + 1) * sub * dt
    trajectory = _replay(parents, episode.start, dt, sub, robot)
    ok = _verify(trajectory, future, radii, fp, episode)
    return Verdict(True if ok else None, horizon_s, cleared, expanded, trajectory)


def _clear(s, people, radii, fp, field, outline, margin) -> np.ndarray:
    """True where the body at state s touches no person (exact) and no static obstacle."""
    ok = np.ones(len(s), dtype=bool)
    if len(radii):
        gap = rect_circle_distance(s[:, 0, None], s[:, 1, None], s[:, 2, None], fp.half_length,
                                   fp.half_width, people[None, :, 0], people[None, :, 1], radii[None, :])
        ok &= (gap >= margin).all(axis=1)
    # a body whose centre is further from everything static than its corners are is clear
    near = ok & (field.at(s[:, 0], s[:, 1]) <= math.hypot(fp.half_length, fp.half_width) + margin)
    if near.any():
        q = s[near]
        c, sn = np.cos(q[:, 2, None]), np.sin(q[:, 2, None])
        px = q[:, 0, None] + c * outline[None, :, 0] - sn * outline[None, :, 1]
        py = q[:, 1, None] + sn * outline[None, :, 0] + c * outline[None, :, 1]
        ok[near] = (field.at(px, py) > margin).all(axis=1)
    return ok


def _replay(parents, start, dt, sub, robot: RobotParams) -> np.ndarray:
    """The escape found: the controls back from the last layer, stepped forward again."""
    idx, controls = 0, []
    for parent, a, _ in reversed(parents):
        controls.append(a[idx])
        idx = parent[idx]
    x, y, th = start
    v = w = t = 0.0
    rows = [(t, x, y, th, v, w)]
    for a in reversed(controls):
        for _ in range(sub):
            v0, w0 = v, w
            v = min(max(v0 + a[0] * dt, robot.min_speed_mps), robot.max_speed_mps)
            w = min(max(w0 + a[1] * dt, -robot.max_yaw_rate_rps), robot.max_yaw_rate_rps)
            vm, wm = 0.5 * (v0 + v), 0.5 * (w0 + w)
            heading = th + 0.5 * wm * dt
            x += vm * math.cos(heading) * dt
            y += vm * math.sin(heading) * dt
            th += wm * dt
            t += dt
            rows.append((t, x, y, th, v, w))
    return np.array(rows)


def _verify(trajectory, future, radii, fp, episode: Episode) -> bool:
    """The world's own exact test at every step: no person's circle and no static box touched."""
    for k, (_, x, y, th, _, _) in enumerate(trajectory):
        if len(radii):
            gap = rect_circle_distance(x, y, th, fp.half_length, fp.half_width,
                                       future[k, :, 0], future[k, :, 1], radii)
            if np.min(gap) < 0.0:
                return False
        if episode.static.clearance(x, y, th, fp) <= 0.0:
            return False
    return True


def planner_limits() -> RobotParams:
    """The robot as the planner drives it (planner.limits), without the motors' lag."""
    from dompi.config import load

    from services.planner.params import PlannerParams

    lim = load().section("planner", PlannerParams).limits
    body = load().footprint
    return RobotParams(length_m=body.length_m, width_m=body.width_m, max_speed_mps=lim.v_max_mps,
                       min_speed_mps=lim.v_min_mps, max_yaw_rate_rps=lim.w_max_rps,
                       max_accel_mps2=lim.accel_mps2, max_yaw_accel_rps2=lim.yaw_accel_rps2,
                       lag_s=0.0)


def judge(task: tuple) -> dict:
    """For a worker: (scenario key, batch seed, run, contact time) → the verdict as a dict."""
    from .batch import _config, scenario_episode
    from .episode import stream

    source, seed, run, contact_s = task
    episode = scenario_episode(source, seed, run)
    horizon = min(contact_s + AFTER_CONTACT_S, episode.timeout_s)
    verdict = search(episode, stream(seed, run, "pedestrians"), horizon,
                     _config().control_dt_s, planner_limits())
    return verdict.to_dict()
