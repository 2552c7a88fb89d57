"""The stack as the launcher sees it on the bus: who is alive, where the robot is, how close
people came, what the planner says. Handlers only record; the launcher's loop reads."""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ..geometry import rect_circle_distance
from ..msgs import SAFETY_LIMITING, BaseState, CmdVel, Goal, LocalPlan, Odometry, Safety, SimTruth, Tracks
from ..node import Node
from ..planning import Status


TRACKS_KEPT = 36000   # tracks messages kept for the run directory: an hour at the scan rate

# a track as one row of tracks.npz (track_rows): these columns, then its covariance's 16
TRACK_COLUMNS = ("id", "x", "y", "vx", "vy", "radius", "confirmed", "structure", "hits", "age")


def track_rows(tracks) -> np.ndarray:
    """Tracks as rows (N×26): TRACK_COLUMNS, then the row-major 4×4 covariance."""
    out = np.empty((len(tracks), len(TRACK_COLUMNS) + 16))
    for i, t in enumerate(tracks):
        out[i, :10] = (t.id, t.x, t.y, t.vx, t.vy, t.radius, t.confirmed, t.structure, t.hits, t.age)
        out[i, 10:] = np.asarray(t.covariance, dtype=np.float64).reshape(16)
    return out


def read_tracks(path) -> tuple[np.ndarray, list[np.ndarray]]:
    """``tracks.npz`` as ``dompi up`` writes it, back: each message's sim time and its rows
    (track_rows). OSError or KeyError for no such file; ValueError for one that is malformed."""
    with np.load(path) as z:
        t, counts, rows, columns = z["sim_time"], z["counts"], z["rows"], tuple(z["columns"])
    if columns != TRACK_COLUMNS or rows.ndim != 2 or rows.shape[1] != len(TRACK_COLUMNS) + 16 \
            or counts.sum() != len(rows) or len(counts) != len(t) or not np.isfinite(rows).all():
        raise ValueError(f"malformed tracks (rows {rows.shape}, {int(counts.sum())} counted)")
    return t, np.split(rows, np.cumsum(counts)[:-1])


def read_truth(path) -> tuple[np.ndarray, np.ndarray]:
    """``truth.npz`` as ``dompi up`` writes it, back: the robot's trail (N×6: sim time, x, y,
    θ, v, w) and the people at each row (N×P×5: x, y, vx, vy, r; 0×0×5 when their number
    changed). OSError or KeyError for no such file; ValueError for one that is malformed."""
    with np.load(path) as z:
        trail, people = np.asarray(z["trail"], dtype=np.float64), z["people"]
    if trail.ndim != 2 or trail.shape[1] < 6:
        raise ValueError(f"the trail must be rows of t, x, y, theta, v, w (got {trail.shape})")
    if people.ndim != 3 or people.shape[2] != 5 or (people.size and len(people) != len(trail)):
        raise ValueError(f"the people must be a P×5 per trail row (got {people.shape})")
    return trail, people


@dataclass
class Seen:
    alive: dict = field(default_factory=dict)        # service -> bool
    odom: Odometry | None = None
    odom_at: float = 0.0
    truth: SimTruth | None = None
    cmd: CmdVel | None = None
    cmd_at: float = 0.0
    status: str = ""
    status_at: float = 0.0
    base: BaseState | None = None
    safety: Safety | None = None
    safety_at: float = 0.0
    safety_limits: int = 0      # times the layer went from passing to limiting (not the start's no_scan)
    collided: bool = False
    min_gap_m: float = math.inf
    nearest_m: float = math.inf
    path_m: float = 0.0         # distance the robot travelled (ground truth)
    trail: list = field(default_factory=list)    # (sim time, x, y, θ, v, w) per truth message
    trail_at: list = field(default_factory=list)  # when each arrived (monotonic)
    people: list = field(default_factory=list)   # their P×5 at each
    tracks: deque = field(default_factory=lambda: deque(maxlen=TRACKS_KEPT))  # (monotonic, rows)
    goals: list = field(default_factory=list)    # Goal messages heard, not yet taken


class Monitor:
    def __init__(self, node: Node, services: list[str], footprint: tuple[float, float]):
        self.node = node
        self.seen = Seen()
        self.half = (footprint[0] / 2.0, footprint[1] / 2.0)
        for s in services:
            self.seen.alive[s] = False
            node.watch_liveliness(s, lambda alive, s=s: self.seen.alive.__setitem__(s, alive))
        node.subscribe("odom", Odometry, self.on_odom, depth=4)
        node.subscribe("sim/truth", SimTruth, self.on_truth, depth=64)
        node.subscribe("cmd_vel", CmdVel, self.on_cmd, depth=4)
        node.subscribe("local_plan", LocalPlan, self.on_plan, depth=4)
        node.subscribe("base/state", BaseState, self.on_base, depth=4)
        node.subscribe("safety", Safety, self.on_safety, depth=8)
        node.subscribe("goal", Goal, self.seen.goals.append, depth=16)
        node.subscribe("tracks", Tracks, self.on_tracks, depth=16)

    def on_odom(self, m: Odometry) -> None:
        self.seen.odom, self.seen.odom_at = m, time.monotonic()

    def on_truth(self, m: SimTruth) -> None:
        s = self.seen
        if s.truth is not None:
            s.path_m += math.hypot(m.x - s.truth.x, m.y - s.truth.y)
        s.truth = m
        s.collided |= m.collision
        s.trail.append((m.sim_time, m.x, m.y, m.theta, m.v, m.w))
        s.trail_at.append(time.monotonic())
        s.people.append(m.pedestrians)
        if len(m.pedestrians):
            p = m.pedestrians
            gaps = rect_circle_distance(m.x, m.y, m.theta, self.half[0], self.half[1], p[:, 0], p[:, 1], p[:, 4])
            s.nearest_m = float(np.min(gaps))
            s.min_gap_m = min(s.min_gap_m, s.nearest_m)

    def on_tracks(self, m: Tracks) -> None:
        # when they reached the bus's far side, as the planner would have them (dompi bench replay)
        self.seen.tracks.append((time.monotonic(), track_rows(m.tracks)))

    def on_cmd(self, m: CmdVel) -> None:
        self.seen.cmd, self.seen.cmd_at = m, time.monotonic()

    def on_plan(self, m: LocalPlan) -> None:
        self.seen.status, self.seen.status_at = m.status, time.monotonic()

    def on_base(self, m: BaseState) -> None:
        self.seen.base = m

    def on_safety(self, m: Safety) -> None:
        s = self.seen
        if m.action in SAFETY_LIMITING and s.safety is not None and s.safety.action not in SAFETY_LIMITING:
            s.safety_limits += 1
        s.safety, s.safety_at = m, time.monotonic()

    def ready_for_goal(self) -> bool:
        """Tracker, planner and bridge alive, odometry flowing, the planner idle for want of a goal
        (at start, or after a restart lost it)."""
        s, now = self.seen, time.monotonic()
        return all(s.alive.get(n) for n in ("tracker", "planner", "base_bridge")) \
            and s.odom is not None and now - s.odom_at < 0.5 \
            and Status.of(s.status) is Status.IDLE and now - s.status_at < 0.5

    def take_goals(self) -> list[Goal]:
        """The goals heard on the bus since the last call (ours included)."""
        out, self.seen.goals[:] = list(self.seen.goals), []
        return out

    def send_goal(self, x: float, y: float, theta: float | None, tolerance: float) -> None:
        self.node.publish("goal", Goal(x=x, y=y, theta=theta, tolerance=tolerance))

    def pose(self) -> tuple[float, float, float] | None:
        """Ground truth in the sim, odometry on the robot."""
        t, o = self.seen.truth, self.seen.odom
        if t is not None:
            return t.x, t.y, t.theta
        if o is not None:
            return o.x, o.y, o.theta
        return None

    def status_line(self, elapsed: float) -> str:
        s, now = self.seen, time.monotonic()
        pose = self.pose()
        parts = [f"t {elapsed:6.1f} s"]
        parts.append(f"pose ({pose[0]:5.2f}, {pose[1]:5.2f}, {pose[2]:+.2f})" if pose else "pose -")
        if s.odom is not None:
            parts.append(f"v {s.odom.v:+.2f} w {s.odom.w:+.2f}")
        if math.isfinite(s.nearest_m):
            parts.append(f"nearest person {s.nearest_m:.2f} m")
        parts.append(f"cmd age {1e3 * (now - s.cmd_at):.0f} ms" if s.cmd else "no cmd yet")
        if s.base is not None:
            parts.append(f"link {s.base.can_link}")
        if s.safety is not None and now - s.safety_at < 1.0:
            m = s.safety
            parts.append("safety clear" if m.action == "clear" else
                         f"safety {m.action} {abs(m.v):.2f}/{abs(m.v_requested):.2f} m/s")
        down = [k for k, v in s.alive.items() if not v]
        parts.append("all up" if not down else "down: " + ",".join(down))
        if s.status:
            parts.append(s.status[:40])
        return " | ".join(parts)
