"""The critic interface: parameters once at construction, then ``score(data)`` every cycle."""

from __future__ import annotations

from ..critic_data import CriticData


class Critic:
    """Adds its cost for every sampled trajectory to ``data.costs``; touches nothing else
    (except ``data.fail_flag``, which only a collision critic may raise).

    A critic is one module that declares its ``name`` (its section in ``planner:`` and its entry
    in ``planner.critics``) and its ``Params`` dataclass; it is built from its own parameters and
    the planner's (``planner``) for what it shares with the rest (limits, the goal threshold)."""

    name = "critic"
    Params: type = object
    dynamic = False            # needs tracks: left out of a planner without them (plain MPPI)

    def __init__(self, params, planner=None):
        self.p = params

    @property
    def enabled(self) -> bool:
        return bool(getattr(self.p, "enabled", True))

    def score(self, data: CriticData) -> None:  # pragma: no cover - interface
        raise NotImplementedError


class PathCritic(Critic):
    """A critic of progress along the reference path: silent without a path and near the goal,
    where the goal critics take over (Nav2's threshold_to_consider)."""

    def __init__(self, params, planner=None, goal_threshold_m: float | None = None):
        super().__init__(params)
        self.goal_threshold_m = goal_threshold_m if goal_threshold_m is not None \
            else planner.goal.threshold_to_consider_m

    def active(self, data) -> bool:
        return len(data.path) >= 2 and data.goal_distance > self.goal_threshold_m

    def target_index(self, data) -> int:
        """The path point ``offset_from_furthest`` beyond the furthest one the batch reaches."""
        return min(data.furthest_reached + self.p.offset_from_furthest, len(data.path) - 1)
