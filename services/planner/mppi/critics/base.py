"""The critic interface: parameters once at construction, then ``score(data)`` every cycle."""

from __future__ import annotations

from ..critic_data import CriticData


class Critic:
    """Adds its cost for every sampled trajectory to ``data.costs``; touches nothing else
    (except ``data.fail_flag``, which only a collision critic may raise)."""

    name = "critic"

    def __init__(self, params):
        self.p = params

    @property
    def enabled(self) -> bool:
        return bool(getattr(self.p, "enabled", True))

    def score(self, data: CriticData) -> None:  # pragma: no cover - interface
        raise NotImplementedError
