"""Parameters: ``config/params.yaml``, environment overrides, and errors that name the key.

Each service declares its section as a frozen dataclass whose fields use :func:`param` (default in
physical units, plus bounds or choices), and reads it with ``load().section("planner", Params)``.
Overrides come from the environment as ``DOMPI__<SECTION>__<KEY>=value`` (parsed as YAML, so
``0.2``, ``true`` and ``[a, b]`` work); ``DOMPI_ROBOT``, ``DOMPI_ROUTER`` and ``DOMPI_CERTS`` are the short
names everybody needs. An error reads like ``params.yaml: zenoh.connect_retry_s must be > 0
(got -1)``.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from . import keys
from .errors import UserError

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_PATH = REPO_ROOT / "config" / "params.yaml"
SECTIONS = ("robot", "zenoh", "node", "lidar", "tracker", "planner", "base_bridge", "safety", "sim", "bench", "viz")
_ENV_PREFIX = "DOMPI__"
_ENDPOINT = re.compile(r"^(tcp|udp|tls|quic|ws|unixsock-stream)/.+$")


class ConfigError(UserError):
    """A parameter file or override that cannot be used; the text names the key and the fix."""


def param(default: Any, *, gt=None, ge=None, lt=None, le=None, choices=None, pattern=None, doc="",
          nonfinite=False):
    """A parameter with its default and its admissible values (checked on load). A float must be
    finite unless ``nonfinite`` says that infinity or NaN means something for it."""
    rules = dict(gt=gt, ge=ge, lt=lt, le=le, choices=choices, pattern=pattern, doc=doc,
                 nonfinite=nonfinite)
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda: type(default)(default), metadata=rules)
    return field(default=default, metadata=rules)


def _type_name(tp) -> str:
    return getattr(tp, "__name__", str(tp))


def _coerce(value: Any, tp: Any, where: str) -> Any:
    """Check ``value`` against the annotation ``tp``; ints are accepted where floats are."""
    origin = typing.get_origin(tp)
    if origin is list:
        (item_tp,) = typing.get_args(tp) or (Any,)
        if not isinstance(value, list):
            raise ConfigError(f"{where} must be a list (got {value!r})")
        return [_coerce(v, item_tp, f"{where}[{i}]") for i, v in enumerate(value)]
    if tp is Any:
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where} must be a number (got {value!r})")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where} must be an integer (got {value!r})")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where} must be true or false (got {value!r})")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where} must be a string (got {value!r})")
        return value
    if not isinstance(value, tp):
        raise ConfigError(f"{where} must be a {_type_name(tp)} (got {value!r})")
    return value


def _check_rules(value: Any, rules: Mapping[str, Any], where: str) -> None:
    if isinstance(value, float) and not math.isfinite(value) and not rules.get("nonfinite"):
        raise ConfigError(f"{where} must be a finite number (got {value!r})")
    bounds = (("gt", ">", lambda a, b: a > b), ("ge", ">=", lambda a, b: a >= b),
              ("lt", "<", lambda a, b: a < b), ("le", "<=", lambda a, b: a <= b))
    for name, symbol, ok in bounds:
        limit = rules.get(name)
        if limit is not None and not ok(value, limit):
            raise ConfigError(f"{where} must be {symbol} {limit} (got {value!r})")
    choices = rules.get("choices")
    if choices is not None and value not in choices:
        raise ConfigError(f"{where} must be one of {list(choices)} (got {value!r})")
    pattern = rules.get("pattern")
    if pattern is not None and not re.match(pattern, value):
        raise ConfigError(f"{where} must match {pattern} (got {value!r})")


def parse_section(cls: type, data: Any, section: str, source: str = "params.yaml"):
    """Build the dataclass ``cls`` from the mapping ``data``, naming any bad key."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: {section} must be a mapping of keys (got {data!r})")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ConfigError(
            f"{source}: {section}.{unknown[0]} is not a known key "
            f"(known: {', '.join(sorted(fields))})"
        )
    hints = typing.get_type_hints(cls)
    values = {}
    for name, f in fields.items():
        if name not in data:
            continue
        where = f"{source}: {section}.{name}"
        if dataclasses.is_dataclass(hints[name]):  # a nested group, e.g. sim.robot
            values[name] = parse_section(hints[name], data[name], f"{section}.{name}", source)
            continue
        value = _coerce(data[name], hints[name], where)
        _check_rules(value, f.metadata, where)
        values[name] = value
    try:
        return cls(**values)
    except ConfigError as exc:          # a check across keys (__post_init__): say where too
        raise ConfigError(f"{source}: {exc}") from None


# --------------------------------------------------------------------------- foundation sections


@dataclass(frozen=True)
class ZenohParams:
    """How a node reaches the bus."""

    mode: str = param("client", choices=("client", "peer"))
    router: str = param("tcp/127.0.0.1:7447", pattern=_ENDPOINT.pattern)
    listen: list[str] = param([])
    connect_retry_s: float = param(1.0, gt=0.0)
    connect_timeout_s: float = param(1.0, gt=0.0)
    # Zenoh drops a message whose link queue stays full this long; its 1 ms is shorter than a
    # loaded host keeps the sending thread descheduled. Under one control period (50 ms).
    wait_before_drop_ms: float = param(20.0, gt=0.0, le=1000.0)
    router_config: str = param("config/zenoh-router.json5")
    certs: str = param("")        # a `dompi certs` directory: mutual TLS (the secure profile)
    identity: str = param("")     # the certificate to present ("" = the node's own)


@dataclass(frozen=True)
class NodeParams:
    """Behaviour of the node base every service shares."""

    queue_depth: int = param(16, ge=1, le=100_000)
    log_throttle_s: float = param(5.0, ge=0.0)
    express: bool = param(True)
    close_timeout_s: float = param(1.0, gt=0.0, le=60.0)


@dataclass(frozen=True)
class FootprintParams:
    """The robot's body, a rectangle about its rotation centre: the one footprint the planner,
    the safety layer, the viewer, dompi up and the benches use (the simulator gives the body it
    simulates its own size, ``sim.robot``, on purpose: a test may make them differ)."""

    length_m: float = param(0.60, gt=0.0, le=10.0)
    width_m: float = param(0.50, gt=0.0, le=10.0)


@dataclass(frozen=True)
class RobotConfig:
    """The ``robot`` section: who the robot is on the bus, and its body."""

    id: str = param(keys.DEFAULT_ROBOT)
    footprint: FootprintParams = param(FootprintParams())


@dataclass(frozen=True)
class Config:
    """The loaded parameter tree; ``section()`` turns one section into its typed dataclass."""

    raw: dict
    path: Path | None
    robot: str
    zenoh: ZenohParams
    node: NodeParams
    sources: dict = field(default_factory=dict)
    footprint: FootprintParams = field(default_factory=FootprintParams)

    def section(self, name: str, cls: type):
        if name not in SECTIONS:
            raise ConfigError(f"unknown section {name!r} (known: {', '.join(SECTIONS)})")
        data = self.raw.get(name) or {}
        source = self.sources.get(name, self._file_name())
        return parse_section(cls, data, name, source)

    def resolve(self, relative: str) -> Path:
        """A path from the file (e.g. ``router_config``) made absolute against the repo root."""
        p = Path(relative)
        return p if p.is_absolute() else REPO_ROOT / p

    def _file_name(self) -> str:
        return self.path.name if self.path else "defaults"


def _yaml_problem(exc: yaml.YAMLError) -> str:
    """One line: PyYAML's message spans several, with a caret drawing."""
    problem = getattr(exc, "problem", None) or str(exc).strip().splitlines()[0]
    mark = getattr(exc, "problem_mark", None)
    return f"{problem} (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else problem


# libyaml's parser where PyYAML was built with it (its wheels are): the same documents, parsed
# ten times faster (30 → 3 ms for params.yaml, which every service and every bench episode reads)
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _read_yaml(path: Path) -> dict:
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"parameter file {path} does not exist (set DOMPI_CONFIG or --config)")
    try:
        data = yaml.load(text, Loader=_LOADER)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path.name}: not valid YAML: {_yaml_problem(exc)}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path.name}: the top level must be a mapping of sections")
    return data


def _apply_env(raw: dict, env: Mapping[str, str], sources: dict) -> None:
    for name, text in env.items():
        if not name.startswith(_ENV_PREFIX):
            continue
        parts = name[len(_ENV_PREFIX):].lower().split("__")
        if len(parts) < 2 or not all(parts):
            raise ConfigError(f"{name}: overrides are named DOMPI__<SECTION>__<KEY> "
                              "(DOMPI__<SECTION>__<GROUP>__<KEY> inside a group)")
        section, *groups, key = parts
        if section not in SECTIONS:
            raise ConfigError(f"{name}: unknown section {section!r} (known: {', '.join(SECTIONS)})")
        try:
            value = yaml.load(text, Loader=_LOADER)
        except yaml.YAMLError as exc:
            raise ConfigError(f"{name}: not a YAML value: {_yaml_problem(exc)}") from None
        target = raw.setdefault(section, {}) or {}
        if not isinstance(target, dict):
            raise ConfigError(f"{name}: section {section} is not a mapping in the file")
        raw[section] = target
        for g in groups:
            inner = target.setdefault(g, {}) or {}
            if not isinstance(inner, dict):
                raise ConfigError(f"{name}: {section}.{g} is not a group")
            target[g] = inner
            target = inner
        target[key] = value
        sources[section] = f"{name} / params.yaml"


def load(path: str | Path | None = None, env: Mapping[str, str] | None = None) -> Config:
    """Load parameters: ``path``, else ``DOMPI_CONFIG``, else ``config/params.yaml``."""
    env = os.environ if env is None else env
    chosen = Path(path or env.get("DOMPI_CONFIG") or DEFAULT_PATH)
    raw = _read_yaml(chosen)
    unknown = sorted(set(raw) - set(SECTIONS))
    if unknown:
        raise ConfigError(
            f"{chosen.name}: {unknown[0]} is not a known section (known: {', '.join(SECTIONS)})"
        )
    sources: dict = {}
    if isinstance(raw.get("robot"), str):          # `robot: r1`, the id alone
        raw["robot"] = {"id": raw["robot"]}
    _apply_env(raw, env, sources)
    if env.get("DOMPI_ROUTER"):
        raw.setdefault("zenoh", {})["router"] = env["DOMPI_ROUTER"]
        sources["zenoh"] = f"DOMPI_ROUTER / {chosen.name}"
    if env.get("DOMPI_CERTS"):
        raw.setdefault("zenoh", {})["certs"] = env["DOMPI_CERTS"]
        sources["zenoh"] = f"DOMPI_CERTS / {sources.get('zenoh', chosen.name)}"
    robot_cfg = parse_section(RobotConfig, raw.get("robot"), "robot", sources.get("robot", chosen.name))
    robot = env.get("DOMPI_ROBOT") or robot_cfg.id
    try:
        keys.check_robot(robot if isinstance(robot, str) else repr(robot))
    except ValueError as exc:
        where = "DOMPI_ROBOT" if env.get("DOMPI_ROBOT") else sources.get("robot", chosen.name)
        raise ConfigError(f"{where}: robot.id: {exc}") from None
    zenoh_params = parse_section(ZenohParams, raw.get("zenoh"), "zenoh", sources.get("zenoh", chosen.name))
    node_params = parse_section(NodeParams, raw.get("node"), "node", sources.get("node", chosen.name))
    return Config(raw=raw, path=chosen, robot=robot, zenoh=zenoh_params, node=node_params,
                  sources=sources, footprint=robot_cfg.footprint)
