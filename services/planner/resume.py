"""Someone who stopped mid-walk may walk on: a second prediction for each of them.

A constant-velocity prediction of a person who stops on the robot's path says they stand there,
so the robot goes round them, on either side, and as often as not on the side they were
walking to: when they walk on, they walk into it. A driver passes a pedestrian who stopped on
the crossing behind them, not in front. So the planner remembers each track's last walking
velocity; while a track stands (slower than ``standing_speed_mps``) within ``memory_s`` of
when it last walked, a copy of it walking on at that velocity joins the predictions (the
dynamic critic's, and the lane's choice of side). Someone who has stood since first seen
gets none.
"""

from __future__ import annotations

import dataclasses
import math

from dompi.msgs import Track


class WalkMemory:
    def __init__(self, params):
        self.p = params
        self._walked: dict[int, tuple[float, float, float]] = {}   # id → vx, vy, when

    def reset(self) -> None:
        self._walked.clear()

    def update(self, tracks, t: float) -> list[Track]:
        """The tracks walking on: one per standing track that walked within memory_s."""
        p, out = self.p, []
        for tr in tracks:
            if tr.structure:
                continue
            speed = math.hypot(tr.vx, tr.vy)
            if speed >= p.walking_speed_mps:
                self._walked[tr.id] = (tr.vx, tr.vy, t)
            elif speed < p.standing_speed_mps and tr.id in self._walked:
                vx, vy, when = self._walked[tr.id]
                if t - when <= p.memory_s:
                    out.append(dataclasses.replace(tr, vx=vx, vy=vy))
        for key in [k for k, (_, _, when) in self._walked.items() if t - when > p.memory_s]:
            del self._walked[key]
        return out
