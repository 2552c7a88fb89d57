"""Someone following the robot at its own pace keeps their distance: not a person to run from.

A constant-velocity prediction of someone walking behind the robot at its speed says they walk
into it the moment it slows: every rollout that stops at the goal meets them, and the least bad
is driving on. In a corridor the robot drove past its goal, the follower stopped behind it, and
neither could get by the other (the suite's `overtaken` with reactive people: six dev runs in
50). People walking behind someone match their pace, as drivers keep their distance to the car
in front. So the planner remembers each track that has walked behind it, its way, within
``speed_margin_mps`` of the robot's speed for ``hold_s`` (the gap held), having slowed by
``slowed_mps`` from the fastest it walked in the last ``memory_s`` when it began to: a *follower*
(whose pace then follows the robot's, slower or faster), left out
of the dynamic critic's predictions (and of the walk-on copies, resume.py) while it stays
behind, within ``range_m``, and closes no faster than ``release_closing_mps``. Someone faster
from behind (the blind `overtaken` walkers close at 0.3 m/s or more), slower and falling behind,
or at the robot's pace because it is their own (they would walk on when it stops) is never a
follower; one who closes in faster than that is one no longer. The safety layer still
sees everyone.
"""

from __future__ import annotations

import math
from collections import deque


class FollowerMemory:
    def __init__(self, params):
        self.p = params
        self._since: dict[int, float] = {}   # id → when it began to follow at the robot's pace
        self._speeds: dict[int, deque] = {}    # id → (t, speed) of the last ``memory_s``
        self._following: set[int] = set()

    def reset(self) -> None:
        self._since.clear()
        self._speeds.clear()
        self._following.clear()

    def update(self, tracks, pose, speed_mps: float, t: float) -> set[int]:
        """The ids of this cycle's followers, for tracks seen from ``pose`` (x, y, θ) with the
        robot driving at ``speed_mps``."""
        p = self.p
        x, y, th = (float(v) for v in pose)
        c, s = math.cos(th), math.sin(th)
        seen = set()
        for tr in tracks:
            seen.add(tr.id)
            rx, ry = tr.x - x, tr.y - y
            behind = rx * c + ry * s < 0.0
            along = tr.vx * c + tr.vy * s
            closing = along - max(speed_mps, 0.0)
            near = math.hypot(rx, ry) <= p.range_m
            speed = math.hypot(tr.vx, tr.vy)
            speeds = self._speeds.setdefault(tr.id, deque())
            speeds.append((t, speed))
            while t - speeds[0][0] > p.memory_s:
                speeds.popleft()
            if tr.id in self._following:
                if not (behind and near and closing <= p.release_closing_mps):
                    self._following.discard(tr.id)
                    self._since.pop(tr.id, None)
                continue
            # keeping pace: the gap holds, and they slowed down to hold it (when it began to:
            # then the robot's pace leads theirs, slower or faster). Someone who walks at the
            # robot's pace because that is their own walks on when it stops: blind walkers at
            # 0.4 m/s behind a robot slowed to theirs walked into it at its goal
            # (same_direction_slow, eval runs 37 and 48)
            slowed = tr.id in self._since or max(v for _, v in speeds) - speed >= p.slowed_mps
            pacing = (behind and near and along >= p.walking_speed_mps and slowed
                      and speed_mps >= p.walking_speed_mps and abs(closing) <= p.speed_margin_mps)
            if not pacing:
                self._since.pop(tr.id, None)
                continue
            start = self._since.setdefault(tr.id, t)
            if t - start >= p.hold_s:
                self._following.add(tr.id)
        for gone in [k for k in self._since if k not in seen]:
            del self._since[gone]
        for gone in [k for k in self._speeds if k not in seen]:
            del self._speeds[gone]
        self._following &= seen
        return set(self._following)
