"""dompi up's goals: its own first, then each new one heard on the bus, all in the outcome."""

from __future__ import annotations

from dataclasses import dataclass, field

from dompi.launch.goals import Goals
from dompi.msgs import Goal


@dataclass
class Seen:
    status: str = "idle: no goal"


@dataclass
class FakeMonitor:
    """The monitor's surface Goals uses: the bus's goals, readiness, pose and status."""

    seen: Seen = field(default_factory=Seen)
    heard: list = field(default_factory=list)
    sent: list = field(default_factory=list)
    where: tuple = (0.0, 0.0, 0.0)

    def take_goals(self):
        out, self.heard = self.heard, []
        return out

    def ready_for_goal(self):
        return self.seen.status.startswith("idle: no goal")

    def send_goal(self, x, y, theta, tolerance):
        self.sent.append((x, y, theta, tolerance))
        self.heard.append(Goal(x=x, y=y, theta=theta, tolerance=tolerance))   # we hear ourselves

    def pose(self):
        return self.where


def test_every_goal_of_a_run_is_in_the_outcome_with_its_own_result():
    m = FakeMonitor()
    goals = Goals((5.0, 0.0, None, 0.25), "scenario")
    assert any("sent" in line for line in goals.step(1.0, 0.0, m)) and m.sent == [(5.0, 0.0, None, 0.25)]
    m.seen.status = "ok"
    assert goals.step(2.0, 0.0, m) == []                   # our own goal, heard back: no new one
    m.where, m.seen.status = (5.1, 0.1, 0.0), "goal reached"
    assert "goal reached 1.0 s after it was sent" in goals.step(2.0, 0.0, m)
    m.heard.append(Goal(x=2.0, y=3.0, tolerance=0.3))     # `dompi goal 2 3` while up runs
    assert "new goal (2.00, 3.00) from the bus" in goals.step(3.0, 0.0, m)
    assert goals.current.source == "bus" and goals.current.reached_at is None
    assert goals.step(4.0, 0.0, m) == []                  # the stale "goal reached" is not this one
    m.where = (2.1, 3.1, 0.0)
    goals.step(7.5, 0.0, m)
    out = goals.outcome(0.0)
    assert [(g["x"], g["y"], g["source"], g["reached"]) for g in out] == \
        [(5.0, 0.0, "scenario", True), (2.0, 3.0, "bus", True)]
    assert out[0]["time_s"] == 1.0 and out[1]["time_s"] == 4.5


def test_a_goal_not_reached_is_in_the_outcome_as_not_reached():
    m = FakeMonitor()
    goals = Goals((5.0, 0.0, None, 0.25), "--goal")
    goals.step(1.0, 0.0, m)
    m.seen.status = "ok"
    m.heard.append(Goal(x=1.0, y=1.0))
    goals.step(2.0, 0.0, m)
    out = goals.outcome(0.0)
    assert [g["reached"] for g in out] == [False, False] and out[0]["sent_after_s"] == 1.0
