"""One critic per module, all behind :class:`Critic`: read CriticData, add to its costs.

Every module here that defines a :class:`Critic` with a ``name`` is found by :data:`CRITICS`;
``planner.critics`` in config/params.yaml chooses and orders them. Adding a critic is one module
and one name in that list (its parameters, a ``Params`` dataclass in the module, default to its
own defaults and may be set under ``planner.<name>``)."""

from __future__ import annotations

import importlib
import pkgutil

from .base import Critic, PathCritic


def _discover() -> dict[str, type[Critic]]:
    found = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name == "base":
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        for obj in vars(module).values():
            if (isinstance(obj, type) and issubclass(obj, Critic) and obj not in (Critic, PathCritic)
                    and obj.__module__ == module.__name__):
                if obj.name in found:
                    raise RuntimeError(f"two critics are called {obj.name!r}: {found[obj.name]} and {obj}")
                found[obj.name] = obj
    return found


CRITICS: dict[str, type[Critic]] = _discover()
__all__ = ["Critic", "PathCritic", "CRITICS"]
