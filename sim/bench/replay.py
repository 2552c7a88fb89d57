"""``dompi bench replay``: a live run's miss, made repeatable in the lockstep simulator.

A live episode (``dompi bench live``, ``dompi up --sim``) runs on the wall clock: its timing is
the host's, and running it again gives another run. Its run directory keeps the sim's ground
truth (``truth.npz``: the robot's trail and the people). This replays the same drawing (batch
seed S, run R: the same people, the same route) in the lockstep simulator with the robot made
to follow the live trail until a time T: the tracker, the planner and the safety layer see every
scan and decide every cycle, but their commands are not applied; from T on the planner drives.
Replayed from several T, it shows from which moment on the state the live robot had decides the
outcome, and the run from that T is a repeatable episode to trace (``follow`` in episode.py).

No map by default, as live; ``--map on`` gives the planner and the tracker the building's map,
as the lockstep bench does.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np

from dompi.errors import UserError
from dompi.launch.monitor import read_tracks, read_truth

from ..realtime import OdomFrame
from .batch import _config, _safety_params, scenario_episode
from .encounters import default_planner
from .episode import run_episode
from .registry import make_planner, make_tracks

# the run directory's name, as dompi bench live makes it: <scenario stem>-<seed>-<run>
RUN_DIR_NAME = re.compile(r"^(?P<scenario>.+)-(?P<seed>\d+)-(?P<run>\d+)$")


def load_trail(run_dir: Path) -> np.ndarray:
    """The live robot's trail (t, x, y, θ, v, w per row) from ``truth.npz``, checked."""
    path = Path(run_dir) / "truth.npz"
    try:
        trail, _ = read_truth(path)
    except (OSError, KeyError, ValueError) as exc:
        raise UserError(f"{path}: no robot trail to replay ({exc})") from None
    if len(trail) < 2:
        raise UserError(f"{path}: the trail must be rows of t, x, y, theta, v, w (got {trail.shape})")
    if not np.isfinite(trail[:, :6]).all() or (np.diff(trail[:, 0]) < 0).any():
        raise UserError(f"{path}: the trail has a non-finite value or goes back in time")
    return trail[:, :6]


def to_world(trail: np.ndarray, start) -> np.ndarray:
    """The trail as the sim records it (``sim/truth`` is in odom: the robot's start pose is its
    origin) in the world's frame, as the lockstep simulator runs; v and w are the body's."""
    if tuple(start) == (0.0, 0.0, 0.0):
        return trail                       # bit for bit, not rotated by zero
    out = trail.copy()
    out[:, 1], out[:, 2] = OdomFrame(start).world_point(trail[:, 1], trail[:, 2])
    out[:, 3] = trail[:, 3] + start[2]
    return out


def follower(trail: np.ndarray, until_s: float):
    """``follow(t)`` for run_episode: the trail's state at t (linear between samples, the
    heading unwrapped), until ``until_s``; None after it."""
    t, heading = trail[:, 0], np.unwrap(trail[:, 3])

    def follow(now: float):
        if now > until_s + 1e-9:
            return None
        th = float(np.interp(now, t, heading))
        if abs(th) > math.pi:   # only then: a recorded heading comes back bit for bit
            th = math.atan2(math.sin(th), math.cos(th))
        return (float(np.interp(now, t, trail[:, 1])), float(np.interp(now, t, trail[:, 2])), th,
                float(np.interp(now, t, trail[:, 4])), float(np.interp(now, t, trail[:, 5])))

    return follow


class RecordedTracks:
    """The live tracks (``tracks.npz``, as ``dompi up`` kept them) in place of a tracker: at each
    scan, the last message that had reached the bus by then, in the world's frame. What the live
    tracker made of its scans, and when, with the lockstep's planner on it."""

    name = "live"

    def __init__(self, run_dir: Path, start):
        path = Path(run_dir) / "tracks.npz"
        try:
            self.t, self.split = read_tracks(path)
        except (OSError, KeyError) as exc:
            raise UserError(f"{path}: no live tracks to replay with ({exc}); a run directory "
                            "from before dompi up kept them has none: use --tracks tracker") from None
        except ValueError as exc:
            raise UserError(f"{path}: {exc}") from None
        self.frame = OdomFrame(start)
        c, s = self.frame.c, self.frame.s
        self.rot = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, c, -s], [0, 0, s, c]])   # x, y, vx, vy

    def update(self, scan, hit_codes, world) -> list:
        from dompi.msgs import Track

        i = int(np.searchsorted(self.t, world.t + 1e-9, side="right")) - 1
        if i < 0:
            return []
        rows = self.split[i]
        x, y = self.frame.world_point(rows[:, 1], rows[:, 2])
        vx, vy = self.frame.world_vector(rows[:, 3], rows[:, 4])
        out = []
        for k, r in enumerate(rows):
            out.append(Track(id=int(r[0]), x=float(x[k]), y=float(y[k]), vx=float(vx[k]), vy=float(vy[k]),
                             radius=float(r[5]), confirmed=bool(r[6]), structure=bool(r[7]),
                             hits=int(r[8]), age=float(r[9]),
                             covariance=self.rot @ r[10:].reshape(4, 4) @ self.rot.T))
        return out


def drawing(run_dir: Path, scenario: str | None, seed: int | None, run: int | None):
    """(scenario, seed, run) of a live run directory: from its name unless given."""
    m = RUN_DIR_NAME.match(Path(run_dir).name)
    if m is None and None in (scenario, seed, run):
        raise UserError(f"{run_dir}: not named <scenario>-<seed>-<run> as dompi bench live names "
                        "its run directories; give --scenario, --seed and --run")
    return (scenario or m["scenario"], int(m["seed"]) if seed is None else seed,
            int(m["run"]) if run is None else run)


def replay(run_dir: Path, until_s: float, scenario: str, seed: int, run: int,
           planner: str | None = None, known_map: bool = False, tracks: str = "tracker"):
    """One lockstep episode of (scenario, seed, run) whose robot follows the live trail until
    ``until_s``; its EpisodeResult (trajectory kept)."""
    episode = scenario_episode(scenario, seed, run)
    trail = to_world(load_trail(run_dir), episode.start)
    name = planner or default_planner()
    p = make_planner(name)
    try:
        source = RecordedTracks(run_dir, episode.start) if tracks == "live" else make_tracks(tracks, known_map)
        result = run_episode(episode, p, source, run, seed, _config(),
                             safety=_safety_params(), known_map=known_map,
                             follow=follower(trail, until_s))
    finally:
        if hasattr(p, "close"):
            p.close()
    result.planner, result.run, result.tracks, result.safety_layer = name, run, tracks, True
    result.source, result.meta, result.known_map = scenario, episode.meta, known_map
    return result


def _row(until_s: float, trail: np.ndarray, r) -> dict:
    i = min(int(np.searchsorted(trail[:, 0], until_s)), len(trail) - 1)
    x, y, th, v, w = trail[i, 1:6]
    return {"until_s": until_s, "outcome": r.outcome, "contact": r.collision_kind,
            "min_gap_m": r.min_ped_gap_m, "time_to_goal_s": r.time_to_goal_s,
            "robot_at_until": {"x": float(x), "y": float(y), "theta_deg": math.degrees(th),
                               "v": float(v), "w": float(w)},
            "error": r.error}


def format_table(rows: list[dict], title: str) -> str:
    lines = [f"### {title}", "",
             "| replayed to (s) | robot then: x, y, θ°, v | outcome | contact | closest gap (m) | time to goal (s) |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        a = r["robot_at_until"]
        gap = "–" if r["min_gap_m"] is None else f"{r['min_gap_m']:.2f}"
        ttg = "–" if r["time_to_goal_s"] is None else f"{r['time_to_goal_s']:.1f}"
        lines.append(f"| {r['until_s']:g} | {a['x']:.2f}, {a['y']:+.2f}, {a['theta_deg']:+.0f}, "
                     f"{a['v']:+.2f} | {r['outcome']} | {r['contact'] or '–'} | {gap} | {ttg} |")
    return "\n".join(lines)


def run(args) -> int:
    run_dir = Path(args.run_dir)
    scenario, seed, run_ = drawing(run_dir, args.scenario, args.seed, args.run)
    trail = load_trail(run_dir)
    rows = []
    for until in args.until:
        r = replay(run_dir, until, scenario, seed, run_, args.planner, args.map == "on", args.tracks)
        rows.append(_row(until, trail, r))
    title = (f"{scenario}, seed {seed}, run {run_}: the live trail of {run_dir.name} replayed, then "
             f"{args.planner or default_planner()} drives (lockstep, tracks: {args.tracks}, "
             f"map {args.map}, safety layer on)")
    table = format_table(rows, title)
    print(table)
    if args.out:
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.with_suffix(".md").write_text(table + "\n")
        out.with_suffix(".json").write_text(json.dumps(
            {"run_dir": str(run_dir), "scenario": scenario, "seed": seed, "run": run_,
             "planner": args.planner or default_planner(), "tracks": args.tracks, "map": args.map,
             "rows": rows}, indent=1))
    return 0
