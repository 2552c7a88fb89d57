"""The goals of one ``dompi up``: its own (the scenario's, or ``--goal``), then every new one sent
on the bus while it runs (``dompi goal``), each with when it was sent and when it was reached, so
the outcome covers them all and not only the first."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from ..planning import Status

ODOMETRY_ALLOWANCE_M = 0.15     # the planner stops on odometry; the sim checks on ground truth


@dataclass
class GoalRun:
    x: float
    y: float
    theta: float | None
    tolerance: float
    source: str                         # "scenario", "--goal" or "bus"
    sent_at: float | None = None        # monotonic
    reached_at: float | None = None
    distance_m: float | None = None     # from the goal when it was reached (truth in the sim)

    @property
    def time_s(self) -> float | None:
        return self.reached_at - self.sent_at if self.reached_at is not None and self.sent_at else None


class Goals:
    def __init__(self, first: tuple | None, source: str):
        self.runs = [GoalRun(*first, source=source)] if first else []
        self._last_send = -math.inf

    @property
    def current(self) -> GoalRun | None:
        return self.runs[-1] if self.runs else None

    @property
    def first(self) -> GoalRun | None:
        return self.runs[0] if self.runs else None

    def step(self, now: float, t0: float, monitor) -> list[str]:
        """One look at the bus: new goals heard, the current one (re)sent, reached or not; the
        lines to say."""
        lines = []
        for goal in monitor.take_goals():
            g = self.current
            if g is not None and math.hypot(goal.x - g.x, goal.y - g.y) < 1e-6 and goal.theta == g.theta:
                continue                        # ours, or the same again
            self.runs.append(GoalRun(goal.x, goal.y, goal.theta, goal.tolerance, "bus", sent_at=now))
            lines.append(f"new goal ({goal.x:.2f}, {goal.y:.2f}) from the bus")
        g = self.current
        if g is None or g.reached_at is not None:
            return lines
        if monitor.ready_for_goal() and now - self._last_send > 1.0:
            monitor.send_goal(g.x, g.y, g.theta, g.tolerance)
            self._last_send = now
            if g.sent_at is None:
                g.sent_at = now
                lines.append(f"stack ready after {now - t0:.1f} s: goal ({g.x:.2f}, {g.y:.2f}) sent")
            else:
                lines.append("the planner lost its goal: sent again")
        pose = monitor.pose()
        if g.sent_at is not None and pose is not None:
            d = math.hypot(pose[0] - g.x, pose[1] - g.y)
            if Status.of(monitor.seen.status) is Status.GOAL_REACHED and d <= g.tolerance + ODOMETRY_ALLOWANCE_M:
                g.reached_at, g.distance_m = now, d
                lines.append(f"goal reached {now - g.sent_at:.1f} s after it was sent")
        return lines

    def outcome(self, t0: float) -> list[dict]:
        out = []
        for g in self.runs:
            d = asdict(g)
            d.update(reached=g.reached_at is not None, time_s=g.time_s,
                     sent_after_s=(g.sent_at - t0) if g.sent_at is not None else None)
            for k in ("sent_at", "reached_at"):
                d.pop(k)
            out.append(d)
        return out
