"""The stack's description (``config/stack.yaml``): which processes make up the robot, the module
each runs, what it puts and subscribes to, and the environment a launcher gives it.

Written once and read by everything that needs the process graph: ``dompi up`` starts its
children from it, the access rules (:mod:`dompi.access`) grant from it, and a test checks the
compose file and the README against it, so none of them can drift from the others.
"""

from __future__ import annotations

import functools
import string
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .config import REPO_ROOT
from .errors import UserError

DEFAULT_PATH = REPO_ROOT / "config" / "stack.yaml"
PROFILES = ("sim", "hardware")
PLACEHOLDERS = ("chassis_port", "lidar_port", "state_dir")
_SERVICE_KEYS = {"module", "profiles", "puts", "subscribes", "watches", "site_wide", "env", "devices"}


@dataclass(frozen=True)
class ServiceSpec:
    """One process of the stack."""

    name: str
    module: str                                   # python -m <module>
    profiles: tuple[str, ...] = ()                # none: only when asked for (viz)
    puts: tuple[str, ...] = ()                    # topics, relative to dompi/<robot>/
    subscribes: tuple[str, ...] = ()
    watches: tuple[str, ...] = ()                 # services whose liveliness it follows ("*": any)
    site_wide: bool = False                       # on every robot of the site, not one
    env: dict[str, dict[str, str]] = field(default_factory=dict)   # profile -> variable -> template
    devices: dict[str, str] = field(default_factory=dict)          # variable -> params.yaml key

    def environment(self, profile: str, **values: object) -> dict[str, str]:
        """The variables a launcher sets for ``profile``, placeholders filled from ``values``."""
        out = {}
        for var, template in self.env.get(profile, {}).items():
            try:
                out[var] = template.format(**values)
            except KeyError as exc:
                raise UserError(f"stack.yaml: services.{self.name}.env.{profile}.{var} needs "
                                f"{{{exc.args[0]}}}, which this launcher does not give") from None
        return out


@dataclass(frozen=True)
class StackSpec:
    services: dict[str, ServiceSpec]              # in start order
    stop_order: tuple[str, ...]

    def in_profile(self, profile: str) -> list[ServiceSpec]:
        return [s for s in self.services.values() if profile in s.profiles]


def _strings(value, where: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise UserError(f"stack.yaml: {where} must be a list of names (got {value!r})")
    return tuple(value)


def _service(name: str, data) -> ServiceSpec:
    where = f"services.{name}"
    if not isinstance(data, dict):
        raise UserError(f"stack.yaml: {where} must be a mapping (got {data!r})")
    unknown = sorted(set(data) - _SERVICE_KEYS)
    if unknown:
        raise UserError(f"stack.yaml: {where}.{unknown[0]} is not a known key "
                        f"(known: {', '.join(sorted(_SERVICE_KEYS))})")
    if not isinstance(data.get("module"), str) or not data["module"]:
        raise UserError(f"stack.yaml: {where}.module must name a Python module")
    profiles = _strings(data.get("profiles", []), f"{where}.profiles")
    for p in profiles:
        if p not in PROFILES:
            raise UserError(f"stack.yaml: {where}.profiles: unknown profile {p!r} (known: {', '.join(PROFILES)})")
    env = data.get("env") or {}
    if not isinstance(env, dict):
        raise UserError(f"stack.yaml: {where}.env must map a profile to its variables")
    for profile, variables in env.items():
        if profile not in profiles:
            raise UserError(f"stack.yaml: {where}.env.{profile}: the service is not in that profile")
        if not isinstance(variables, dict) or not all(isinstance(v, str) for v in variables.values()):
            raise UserError(f"stack.yaml: {where}.env.{profile} must map variables to text")
        for var, template in variables.items():
            named = {f for _, f, _, _ in string.Formatter().parse(template) if f is not None}
            bad = sorted(named - set(PLACEHOLDERS))
            if bad:
                raise UserError(f"stack.yaml: {where}.env.{profile}.{var}: unknown placeholder "
                                f"{{{bad[0]}}} (known: {', '.join(PLACEHOLDERS)})")
    devices = data.get("devices") or {}
    if not isinstance(devices, dict) or not all(isinstance(v, str) for v in devices.values()):
        raise UserError(f"stack.yaml: {where}.devices must map variables to params.yaml keys")
    return ServiceSpec(name=name, module=data["module"], profiles=profiles,
                       puts=_strings(data.get("puts", []), f"{where}.puts"),
                       subscribes=_strings(data.get("subscribes", []), f"{where}.subscribes"),
                       watches=_strings(data.get("watches", []), f"{where}.watches"),
                       site_wide=bool(data.get("site_wide", False)),
                       env={p: dict(v) for p, v in env.items()}, devices=dict(devices))


def parse(data, source: str = "stack.yaml") -> StackSpec:
    if not isinstance(data, dict) or not isinstance(data.get("services"), dict):
        raise UserError(f"{source}: needs a `services` mapping")
    unknown = sorted(set(data) - {"services", "stop_order"})
    if unknown:
        raise UserError(f"{source}: {unknown[0]} is not a known key (known: services, stop_order)")
    services = {name: _service(name, spec) for name, spec in data["services"].items()}
    stop = _strings(data.get("stop_order", []), "stop_order")
    if sorted(stop) != sorted(services):
        raise UserError(f"{source}: stop_order must name every service once "
                        f"(services: {', '.join(services)}; stop_order: {', '.join(stop)})")
    return StackSpec(services=services, stop_order=stop)


@functools.lru_cache(maxsize=4)
def load(path: str | Path = DEFAULT_PATH) -> StackSpec:
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise UserError(f"cannot read the stack description {path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        raise UserError(f"{path.name}: not valid YAML{at}") from None
    return parse(data, path.name)
