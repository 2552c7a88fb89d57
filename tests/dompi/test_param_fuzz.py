"""Any value for any parameter through the environment gives a valid configuration or one line
naming the key: never a traceback, never NaN or infinity accepted where no parameter says so."""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
import typing
from unittest import mock

from hypothesis import given, settings
from hypothesis import strategies as st

from dompi import config
from dompi.config import ConfigError, NodeParams, RobotConfig, ZenohParams, load
from dompi.safety import SafetyParams
from services.base_bridge.params import BaseBridgeParams
from services.lidar.params import LidarParams
from services.planner.params import PlannerParams
from services.tracker.params import TrackerParams
from services.viz.params import VizParams
from sim.config import SimConfig

SECTIONS = {"robot": RobotConfig, "zenoh": ZenohParams, "node": NodeParams, "lidar": LidarParams, "tracker": TrackerParams,
            "planner": PlannerParams, "base_bridge": BaseBridgeParams, "safety": SafetyParams,
            "sim": SimConfig, "viz": VizParams}


def leaves(cls, prefix=()):
    """(path, field) of every parameter, groups opened."""
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        if dataclasses.is_dataclass(hints[f.name]):
            yield from leaves(hints[f.name], (*prefix, f.name))
        else:
            yield (*prefix, f.name), f


PARAMS = [(section, path, f) for section, cls in SECTIONS.items() for path, f in leaves(cls)]

VALUES = st.one_of(
    st.sampled_from([".nan", ".inf", "-.inf", "nan", "inf", "1e308", "1e400", "-1", "0", "-0.0",
                     "1e-300", "99999999999999999999999", "[]", "{}", "~", "true", "''", "[", "]:",
                     "{a: 1}", "[1, .nan]", "abc", "0x10", "1_000"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10**30, 10**30).map(str),
    st.text(max_size=12),
)


_read_once = functools.lru_cache(maxsize=1)(config._read_yaml)


def cached_read(path):
    """params.yaml read once: the test is about the overrides, and a read per case is slow."""
    return copy.deepcopy(_read_once(path))


def non_finite(value) -> bool:
    if isinstance(value, float):
        return not math.isfinite(value)
    if isinstance(value, (list, tuple)):
        return any(non_finite(v) for v in value)
    return False


@settings(max_examples=600, deadline=None)
@given(st.sampled_from(PARAMS), VALUES)
def test_any_value_for_any_parameter_is_taken_or_refused_naming_the_key(target, text):
    with mock.patch.object(config, "_read_yaml", cached_read):
        check(target, text)


def test_every_parameter_refuses_nan_infinity_and_garbage_naming_it():
    with mock.patch.object(config, "_read_yaml", cached_read):
        for target in PARAMS:
            for text in (".nan", "-.inf", "1e400", "abc", "[", "{a: 1}"):
                check(target, text)


def check(target, text):
    section, path, field = target
    var = "DOMPI__" + "__".join((section, *path)).upper()
    dotted = ".".join((section, *path))
    try:
        cfg = load(env={var: text})
        params = cfg.section(section, SECTIONS[section])
    except ConfigError as exc:
        message = str(exc)
        assert "\n" not in message, message
        assert var in message and (dotted in message or "YAML" in message or section in message), message
        return
    value = params
    for name in path:
        value = getattr(value, name)
    if non_finite(value):
        assert field.metadata.get("nonfinite"), f"{dotted} took {value!r} from {text!r}"
