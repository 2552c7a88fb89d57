"""Scenario files: a world, a start, a goal and pedestrians, with per-episode randomisation.

A scenario is YAML (schema in ``sim/scenarios/README.md``). Any number may instead be
``{uniform: [lo, hi]}`` or ``{choice: [a, b, ...]}``; those are drawn for each episode, in one
fixed order, from the episode's scenario stream. Errors name the file and the
field: ``crossing_fast.yaml: pedestrians[1].speed_mps: must be a number or {uniform: [lo, hi]}``.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

from dompi.errors import UserError

from .pedestrians import PedestrianSpec
from .world import Box, Circle, StaticWorld, wall

SCENARIO_STREAM = 0   # the drawing's random stream of an episode (sim/bench/episode.py STREAMS)
SCENARIO_DIR = Path(__file__).parent / "scenarios"


class Draws:
    """``draw(seed, run)`` for anything with ``episode(seed, rng)`` (a scenario file, a family)."""

    def draw(self, seed: int, run: int) -> "Episode":
        """Episode ``run`` under batch seed ``seed``: the lockstep bench's and the live sim's
        (``dompi up --seed S --run R``) are the same drawing, so their results line up."""
        return self.episode(seed, np.random.default_rng([seed, run, SCENARIO_STREAM]))

Draw = Callable[[np.random.Generator], float]


class ScenarioError(UserError):
    """A scenario file that cannot be used; the text names the file and the field."""


@dataclass
class Episode:
    """One concrete episode of a scenario: every random value drawn."""

    name: str
    seed: int
    timeout_s: float
    start: tuple[float, float, float]
    goal: tuple[float, float, float | None]
    goal_tolerance_m: float
    route: np.ndarray
    static: StaticWorld
    pedestrians: list[PedestrianSpec] = field(default_factory=list)
    meta: dict = field(default_factory=dict)   # what generated it (an encounter's family, layout)


class _Fields:
    """Reads one mapping of the file, remembering where it is for error messages."""

    def __init__(self, data: Any, where: str, source: str):
        if not isinstance(data, dict):
            raise ScenarioError(f"{source}: {where or 'the file'}: must be a mapping (got {data!r})")
        self.data, self.where, self.source = data, where, source
        self.used: set[str] = set()

    def _path(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def fail(self, key: str, reason: str):
        raise ScenarioError(f"{self.source}: {self._path(key)}: {reason}")

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = ...):
        self.used.add(key)
        if key not in self.data:
            if default is ...:
                close = difflib.get_close_matches(key, [str(k) for k in self.data], n=1)
                self.fail(key, "is required" + (f" (is {close[0]!r} a misspelling of it?)" if close else ""))
            return default
        return self.data[key]

    def number(self, key: str, default: Any = ..., lo=-math.inf, hi=math.inf) -> Draw:
        value = self.raw(key, default)
        return _number(value, self._path(key), self.source, lo, hi)

    def point(self, key: str, dims: tuple[int, ...] = (2,), default: Any = ...) -> list[Draw]:
        value = self.raw(key, default)
        return _point(value, self._path(key), self.source, dims)

    def sub(self, key: str, default: Any = ...) -> "_Fields":
        return _Fields(self.raw(key, default), self._path(key), self.source)

    def items(self, key: str) -> list["_Fields"]:
        value = self.raw(key, [])
        if not isinstance(value, list):
            self.fail(key, f"must be a list (got {value!r})")
        return [_Fields(v, f"{self._path(key)}[{i}]", self.source) for i, v in enumerate(value)]

    def done(self) -> None:
        extra = sorted(set(self.data) - self.used)
        if extra:
            self.fail(extra[0], f"is not a known field here (known: {', '.join(sorted(self.used))})")


def _number(value, where: str, source: str, lo=-math.inf, hi=math.inf) -> Draw:
    def check(x: float) -> float:
        if not math.isfinite(x):
            raise ScenarioError(f"{source}: {where}: must be a finite number (got {x})")
        if not lo <= x <= hi:
            raise ScenarioError(f"{source}: {where}: must be in [{lo}, {hi}] (got {x})")
        return x

    if isinstance(value, (int, float)) and not isinstance(value, bool):
        x = check(float(value))
        return lambda rng: x
    if isinstance(value, dict) and len(value) == 1:
        (kind, args), = value.items()
        if kind == "uniform" and isinstance(args, list) and len(args) == 2 and all(
                isinstance(a, (int, float)) and not isinstance(a, bool) for a in args):
            a, b = float(args[0]), float(args[1])
            if a > b:
                raise ScenarioError(f"{source}: {where}: uniform bounds must be [lo, hi] (got {args})")
            check(a), check(b)
            return lambda rng: float(rng.uniform(a, b))
        if kind == "choice" and isinstance(args, list) and args and all(
                isinstance(a, (int, float)) and not isinstance(a, bool) for a in args):
            options = [check(float(a)) for a in args]
            return lambda rng: float(options[int(rng.integers(len(options)))])
    raise ScenarioError(
        f"{source}: {where}: must be a number, {{uniform: [lo, hi]}} or {{choice: [...]}} "
        f"(got {value!r})")


def _point(value, where: str, source: str, dims: tuple[int, ...]) -> list[Draw]:
    if not isinstance(value, list) or len(value) not in dims:
        want = " or ".join(str(d) for d in dims)
        raise ScenarioError(f"{source}: {where}: must be a list of {want} numbers (got {value!r})")
    return [_number(v, f"{where}[{i}]", source) for i, v in enumerate(value)]


@dataclass
class Scenario(Draws):
    """A parsed scenario file; :meth:`episode` draws one concrete episode from it."""

    name: str
    description: str
    source: str
    _build: Callable[[np.random.Generator], dict]

    def episode(self, seed: int, rng: np.random.Generator) -> Episode:
        return Episode(name=self.name, seed=seed, **self._build(rng))



def load(name_or_path: str | Path) -> Scenario:
    """A scenario by name (a file in sim/scenarios/) or by path to any YAML file."""
    path = Path(name_or_path)
    if not path.suffix:
        path = SCENARIO_DIR / f"{name_or_path}.yaml"
    if not path.exists():
        known = ", ".join(sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml")))
        raise ScenarioError(f"no scenario {name_or_path!r} (a file path, or one of: {known})")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path.name}: not valid YAML: {exc}") from None
    return parse(data, path.name, default_name=path.stem)


def parse(data: Any, source: str, default_name: str = "scenario") -> Scenario:
    """Check the whole file now, so a bad field fails before any episode runs."""
    top = _Fields(data, "", source)
    name = top.raw("name", default_name)
    description = top.raw("description", "")
    timeout = top.number("timeout_s", 40.0, lo=0.1)
    robot = top.sub("robot")
    start = robot.point("start", (2, 3))
    goal = robot.point("goal", (2, 3))
    tolerance = robot.number("goal_tolerance_m", 0.25, lo=0.01)
    robot.done()
    route = [_point(p, f"route[{i}]", source, (2,)) for i, p in enumerate(top.raw("route", []) or [])]
    world = top.sub("world", {})
    bounds = world.point("bounds", (4,), [-2.0, -6.0, 16.0, 6.0])
    walls, boxes, circles = [], [], []
    for w in world.items("walls"):
        walls.append((w.point("from"), w.point("to"), w.number("thickness_m", 0.1, lo=0.01)))
        w.done()
    for b in world.items("boxes"):
        boxes.append((b.point("center"), b.point("size"), b.number("yaw_rad", 0.0)))
        b.done()
    for c in world.items("circles"):
        circles.append((c.point("center"), c.number("radius_m", lo=0.01)))
        c.done()
    world.done()
    peds = []
    for p in top.items("pedestrians"):
        start_xy = p.point("start")
        if p.has("heading_rad") == p.has("waypoints"):
            p.fail("heading_rad", "give exactly one of heading_rad (a straight walk) or waypoints")
        heading = p.number("heading_rad") if p.has("heading_rad") else None
        distance = p.number("distance_m", 1000.0, lo=0.0) if heading is not None else None
        waypoints = [_point(w, f"{p.where}.waypoints[{i}]", source, (2,))
                     for i, w in enumerate(p.raw("waypoints", []) or [])]
        if heading is None and not waypoints:
            p.fail("waypoints", "needs at least one waypoint")
        speed = p.number("speed_mps", lo=0.0, hi=5.0)
        radius = p.number("radius_m", 0.3, lo=0.05, hi=2.0)
        delay = p.number("start_delay_s", 0.0, lo=0.0)
        stop_go = None
        if p.has("stop_and_go"):
            sg = p.sub("stop_and_go")
            stop_go = (sg.number("walk_s", lo=0.01), sg.number("stop_s", lo=0.0))
            sg.done()
        jitter = p.number("jitter_mps", 0.0, lo=0.0, hi=1.0)
        p.done()
        peds.append((start_xy, heading, distance, waypoints, speed, radius, delay, stop_go, jitter))
    top.done()

    def draw(point: list[Draw], rng) -> list[float]:
        return [d(rng) for d in point]

    def build(rng: np.random.Generator) -> dict:
        # Draw in file order: the same seed gives the same episode on every machine.
        s = draw(start, rng)
        g = draw(goal, rng)
        tol = tolerance(rng)
        rt = [draw(p, rng) for p in route]
        bx = draw(bounds, rng)
        static_boxes = [wall(*draw(a, rng), *draw(b, rng), t(rng)) for a, b, t in walls]
        static_boxes += [Box(*draw(c, rng), *draw(sz, rng), yaw(rng)) for c, sz, yaw in boxes]
        static_circles = [Circle(*draw(c, rng), r(rng)) for c, r in circles]
        specs = []
        for i, (sxy, hd, dist, wps, sp, rad, dl, sg, jt) in enumerate(peds):
            p0 = np.array(draw(sxy, rng))
            if hd is not None:
                h, d = hd(rng), dist(rng)
                pts = np.array([p0, p0 + d * np.array([math.cos(h), math.sin(h)])])
            else:
                pts = np.array([p0] + [draw(w, rng) for w in wps])
            walk_stop = (sg[0](rng), sg[1](rng)) if sg else (None, None)
            specs.append(PedestrianSpec(id=i + 1, waypoints=pts, speed_mps=sp(rng),
                                        radius_m=rad(rng), start_delay_s=dl(rng),
                                        walk_s=walk_stop[0], stop_s=walk_stop[1], jitter_mps=jt(rng)))
        start3 = (s[0], s[1], s[2] if len(s) == 3 else 0.0)
        goal3 = (g[0], g[1], g[2] if len(g) == 3 else None)
        places = [("robot.start", start3[:2]), ("robot.goal", goal3[:2])]
        places += [(f"pedestrians[{i}].start", tuple(sp.waypoints[0])) for i, sp in enumerate(specs)]
        for field_name, (x, y) in places:
            if not (bx[0] <= x <= bx[2] and bx[1] <= y <= bx[3]):
                raise ScenarioError(f"{source}: {field_name}: ({x:g}, {y:g}) is outside the world "
                                    f"(world.bounds {[round(b, 3) for b in bx]})")
        path_pts = [start3[:2]] + rt + [goal3[:2]]
        return dict(timeout_s=timeout(rng), start=start3, goal=goal3, goal_tolerance_m=tol,
                    route=densify(np.array(path_pts, dtype=np.float64)),
                    static=StaticWorld(static_boxes, static_circles, tuple(bx)), pedestrians=specs)

    build(np.random.default_rng(0))   # one draw now: a start or goal outside the world fails at load
    return Scenario(name=name, description=description, source=source, _build=build)


def densify(points: np.ndarray, spacing_m: float = 0.05) -> np.ndarray:
    """A polyline resampled every ``spacing_m``, as N×3 poses with the heading of each segment."""
    out = [points[0]]
    for a, b in zip(points[:-1], points[1:]):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / spacing_m)))
        out.extend(a + (b - a) * (k / n) for k in range(1, n + 1))
    xy = np.array(out)
    d = np.diff(xy, axis=0)
    heading = np.arctan2(d[:, 1], d[:, 0]) if len(d) else np.zeros(0)
    heading = np.append(heading, heading[-1] if len(heading) else 0.0)
    return np.column_stack([xy, heading])
