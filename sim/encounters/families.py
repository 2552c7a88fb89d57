"""The encounter families: each turns its drawn parameters into people timed to meet the robot.

A builder gets a :class:`Context` (the layout, the random stream, the family's ranges from
families.yaml and the robot's nominal timing) and returns the people as dicts of
:class:`sim.pedestrians.PedestrianSpec` fields. Timing assumes the robot that ignores people:
it leaves after ``robot_start_delay_s`` and drives the route at ``robot_speed_mps``, so the
pure-pursuit baseline really meets them (tests/sim/test_encounters.py shows it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dompi.errors import UserError

from ..world import Box
from .layout import END_M, Layout

WALK_ON_M = 3.0      # people walk on this far past the robot's route


@dataclass
class Context:
    layout: Layout
    rng: np.random.Generator
    spec: dict
    timing: dict

    def u(self, key: str) -> float:
        lo, hi = self.spec[key]
        return float(self.rng.uniform(lo, hi))

    def choice(self, key: str):
        options = self.spec[key]
        return options[int(self.rng.integers(len(options)))]

    def side(self) -> int:
        return 1 if self.rng.uniform() < 0.5 else -1

    def robot_at(self, s: float) -> float:
        """When the robot that ignores people has its centre at s along the route."""
        return self.timing["robot_start_delay_s"] + s / self.timing["robot_speed_mps"]

    def meet_jitter(self) -> float:
        return float(self.rng.uniform(*self.timing["meet_jitter_s"]))


def _person(waypoints, speed, delay=0.0, walk_s=None, stop_s=None) -> dict:
    return dict(waypoints=np.asarray(waypoints, dtype=np.float64), speed_mps=float(speed),
                start_delay_s=max(0.0, float(delay)), walk_s=walk_s, stop_s=stop_s)


def _crossing_walk(ctx: Context, s_m: float, angle: float, side: int, speed: float,
                   arrive_t: float, stop_d: float | None = None) -> tuple[np.ndarray, float, float]:
    """Waypoints, delay and the walk time to the route for a person from ``side`` crossing the
    route at s_m (at angle to the robot's heading), reaching it (or the point stop_d on the
    route's cross-section) at ``arrive_t``."""
    lay = ctx.layout
    e = np.array([math.cos(angle), -side * math.sin(angle)])   # from side +1 (left) towards −d
    d_t = 0.0 if stop_d is None else stop_d
    target = lay.at(s_m, d_t)
    sin = max(math.sin(angle), 1e-3)
    dist = max(0.5, min((lay.lateral_max_m - side * d_t) / sin, speed * max(arrive_t, 0.0)))
    start = target - e * dist
    end = target + e * ((lay.lateral_max_m + side * d_t) / sin + WALK_ON_M)
    delay = arrive_t - dist / speed
    return np.array([start, target, end]), delay, dist / speed


def head_on(ctx: Context) -> list[dict]:
    d, speed = ctx.u("offset_m"), ctx.u("speed_mps")
    s0 = min(ctx.u("start_ahead_m"), ctx.layout.length_m - 0.3)
    return [_person(ctx.layout.along(s0, -2.5, d), speed)]


def overtaking(ctx: Context) -> list[dict]:
    d, speed, s0 = ctx.u("offset_m"), ctx.u("speed_mps"), ctx.u("start_ahead_m")
    return [_person(ctx.layout.along(s0, ctx.layout.length_m + 2.5, d), speed)]


def overtaken(ctx: Context) -> list[dict]:
    """Someone faster from behind, passing beside the robot's line; in a corridor no nearer the
    wall than ``wall_gap_m`` (shoulder to wall), as people walk: drawn farther out, their body
    ran along inside the wall, merged with it in every scan."""
    side, offset = ctx.side(), ctx.u("offset_m")
    speed, behind = ctx.u("speed_mps"), ctx.u("start_behind_m")
    room = ctx.layout.face_m - ctx.timing["radius_m"][1] - ctx.spec["wall_gap_m"]
    d = side * min(offset, room)
    return [_person(ctx.layout.along(-behind, ctx.layout.length_m + 2.5, d), speed)]


def crossing(ctx: Context) -> list[dict]:
    angle = math.radians(ctx.u("angle_deg"))
    if ctx.layout.kind == "aisle":   # through a cross-aisle: nearly square to the aisle
        angle = math.pi / 2 + (angle - math.pi / 2) / 6
    side, speed, s_m = ctx.side(), ctx.u("speed_mps"), ctx.u("meet_at_m")
    arrive = ctx.robot_at(s_m) + ctx.meet_jitter()
    pts, delay, _ = _crossing_walk(ctx, s_m, angle, side, speed, arrive)
    if ctx.layout.kind == "aisle":
        half = ctx.timing["cross_aisle_half_m"]
        ctx.layout.gaps.append((0, s_m - half, s_m + half))
    return [_person(pts, speed, delay)]


def emergence(ctx: Context) -> list[dict]:
    """A person steps out from behind an occluder (a box in a hall, a shelf end in an aisle)
    when the robot's front is ``warning_m`` from their edge, along the route, and walks on to
    cross the route when the robot gets there.

    They wait just behind the occluder's far edge (s2) and walk along s = s_p towards the route.
    From the robot at s_r, the occluder's corner (s2, d_b) hides everything beyond the line
    d_vis = d_b·(s_p − s_r)/(s2 − s_r) at their walk; they are seen when their edge crosses it.
    In a hall the occluder's distance d_b is chosen so that happens at the drawn warning; in an
    aisle it is the shelf's face and their speed is chosen instead."""
    lay, r, v_r = ctx.layout, ctx.timing["radius_m"][1], ctx.timing["robot_speed_mps"]
    side, speed, s_p, warning = ctx.side(), ctx.u("speed_mps"), ctx.u("meet_at_m"), ctx.u("warning_m")
    behind = 0.15                                   # the person waits this close behind the edge
    s2 = s_p - r - behind                           # the occluder's far edge along the route
    reach = warning + 0.3 + r                       # robot centre to their walk at first sight
    shadow = (reach - r - behind) / reach           # d_b / d_vis
    if lay.kind == "aisle":
        d_b = lay.face_m
        d_vis = d_b / shadow
        speed = min(max(v_r * (d_vis + r) / reach, 0.5), 1.6)
    else:
        d_vis = speed * reach / v_r - r             # seen just when the robot is `reach` away
        d_b = min(max(d_vis * shadow, 0.7), lay.face_m - 1.2)
        d_vis = d_b / shadow
    d0 = d_vis + r + 0.4                            # where they wait: inside the shadow
    if lay.kind == "aisle":
        half = ctx.timing["cross_aisle_half_m"]
        lay.shelf_depth_m = max(lay.shelf_depth_m, d0 - d_b + 0.3)
        lay.gaps.append((0, s2, s2 + 2 * half))
    else:
        length = ctx.u("occluder_length_m")
        depth = min(max(ctx.u("occluder_depth_m"), d0 - d_b + 0.3), lay.face_m - 0.1 - d_b)
        lay.boxes.append(Box(s2 - length / 2, side * (d_b + depth / 2), length, depth))
        d0 = min(d0, d_b + depth - 0.1)
    delay = ctx.robot_at(s_p) + ctx.meet_jitter() - d0 / speed
    far = -side * (lay.lateral_max_m + WALK_ON_M)
    return [_person([[s_p, side * d0], [s_p, 0.0], [s_p, far]], speed, delay)]


def group(ctx: Context) -> list[dict]:
    n, formation, motion = int(ctx.choice("size")), ctx.choice("formation"), ctx.choice("motion")
    spacing, speed = ctx.u("spacing_m"), ctx.u("speed_mps")
    angle, d, s_m = math.radians(ctx.u("angle_deg")), ctx.u("offset_m"), ctx.u("meet_at_m")
    side = ctx.side()
    arrive = ctx.robot_at(s_m) + ctx.meet_jitter()
    lay, people = ctx.layout, []
    for i in range(n):
        k = i - (n - 1) / 2
        if motion == "head_on":
            # they meet the robot head on: start where the walk, at the robot's closing speed,
            # brings the middle of the group to s_m at the robot's time there
            s0 = s_m + speed * arrive + (i * spacing if formation == "line" else 0.0)
            di = d + (k * spacing if formation == "abreast" else 0.0)
            # in the hall, and a line in file there: each the spacing before the next at most,
            # and halting in file at the hall's end, not all on one spot at either
            back = (n - 1 - i) * spacing if formation == "line" else 0.0
            s0 = min(s0, lay.length_m + 2.0 - back)
            people.append(_person(lay.along(s0, -2.5 + (i * spacing if formation == "line" else 0.0), di),
                                  speed))
        elif formation == "abreast":   # side by side: each crosses the route a little apart
            at = s_m + k * spacing / max(math.sin(angle), 1e-3)
            pts, delay, _ = _crossing_walk(ctx, at, angle, side, speed, arrive)
            people.append(_person(pts, speed, delay))
        else:                          # in a line: the same crossing, one behind the other
            if i == 0:
                lead, delay, _ = _crossing_walk(ctx, s_m, angle, side, speed, arrive)
            people.append(_person(_behind(lay, lead, angle, spacing, i * spacing), speed, delay))
    return people


def _behind(lay: Layout, walk: np.ndarray, angle: float, spacing: float, back_m: float) -> np.ndarray:
    """The walk of someone ``back_m`` behind its walker on their way, setting off with them: back
    along the crossing line as far as the hall lets anyone stand (``lateral_max_m``), then along
    the wall, back the way the crossing runs along the route unless the hall ends there (then
    the other way), the corner cut ``spacing`` each way so that two in the line never round it
    closer than about 0.9 × ``spacing``. So a line sets off together and keeps its spacing;
    waiting at one start point for their turn, its people would stand inside one another."""
    if back_m <= 0.0:
        return walk
    start, target = walk[0], walk[1]
    dist = float(np.hypot(*(target - start)))
    e = (target - start) / max(dist, 1e-9)
    line = lay.lateral_max_m / max(math.sin(angle), 1e-3)    # the crossing line inside the hall
    corner = target - e * line
    ahead = 1.0 if e[0] >= 0.0 else -1.0                     # the crossing's way along the route
    cb = min(spacing, 0.5 * line)
    b = corner + e * cb                                      # the cut corner, on the crossing line
    u = back_m - float(np.hypot(*(b - start))) * (1.0 if dist <= line - cb else -1.0)
    if u <= 0.0:                                             # still on the crossing line
        return np.vstack([b + e * -u, walk[1:]])
    lo, hi = -END_M + 0.5, lay.length_m + END_M - 0.5
    for along in (-ahead, ahead):
        a = corner + np.array([along * spacing, 0.0])        # and on the wall's
        cut = float(np.hypot(*(a - b)))
        if u <= cut:
            return np.vstack([b + (a - b) / cut * u, b, walk[1:]])
        wait = a + np.array([along * (u - cut), 0.0])
        if lo <= wait[0] <= hi:
            return np.vstack([wait, a, b, walk[1:]])
    raise UserError(f"group: a line {back_m:.1f} m long does not fit along the hall's wall; "
                    "draw fewer people (size) or closer (spacing_m)")


def stop_and_go(ctx: Context) -> list[dict]:
    angle, side, speed = math.radians(ctx.u("angle_deg")), ctx.side(), ctx.u("speed_mps")
    if ctx.layout.kind == "aisle":
        angle = math.pi / 2 + (angle - math.pi / 2) / 6
    s_m, stop_s, stop_d = ctx.u("meet_at_m"), ctx.u("stop_s"), ctx.u("stop_offset_m")
    arrive = ctx.robot_at(s_m) - 1.0 + ctx.meet_jitter()   # they are standing there when it comes
    pts, delay, walk = _crossing_walk(ctx, s_m, angle, side, speed, arrive, stop_d)
    if ctx.layout.kind == "aisle":
        half = ctx.timing["cross_aisle_half_m"]
        ctx.layout.gaps.append((0, s_m - half, s_m + half))
    return [_person(pts, speed, delay, walk_s=walk, stop_s=stop_s)]


def turning(ctx: Context) -> list[dict]:
    """Head-on on a lane beside the route, then a turn across it near the robot."""
    side, lane, turn = ctx.side(), ctx.u("lane_offset_m"), math.radians(ctx.u("turn_deg"))
    speed, s_m = ctx.u("speed_mps"), ctx.u("meet_at_m")
    arrive = ctx.robot_at(s_m) + ctx.meet_jitter()
    e = np.array([-math.cos(turn), -side * math.sin(turn)])
    leg2 = lane / math.sin(turn)
    corner = np.array([s_m, 0.0]) - e * leg2
    leg1 = max(1.0, speed * arrive - leg2)
    leg1 = min(leg1, ctx.layout.length_m + 2.5 - corner[0])
    start = corner + np.array([leg1, 0.0])
    delay = arrive - (leg1 + leg2) / speed
    end = np.array([s_m, 0.0]) + e * (ctx.layout.lateral_max_m / math.sin(turn))
    return [_person([start, corner, [s_m, 0.0], end], speed, delay)]


def standing(ctx: Context) -> list[dict]:
    """Someone standing in a passage the robot fits through with at least 0.15 m each side."""
    lay, r = ctx.layout, ctx.timing["radius_m"][1]
    passage, s = ctx.u("passage_m"), ctx.u("at_m")
    d = -lay.face_m + passage + r
    d = min(d, lay.face_m - r - 0.02) * ctx.side()
    return [_person([lay.at(s, d)], 0.0)]


BUILDERS = {f.__name__: f for f in (head_on, overtaking, overtaken, crossing, emergence, group,
                                     stop_and_go, turning, standing)}
# families whose people cross the route: on a straight one
STRAIGHT = {"crossing", "emergence", "group", "stop_and_go", "turning", "standing", "mixed"}
