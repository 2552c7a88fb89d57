"""Zenoh key expressions: ``dompi/<robot>/<topic>``, so a fleet can share one router mesh."""

from __future__ import annotations

import os
import re

PREFIX = "dompi"
DEFAULT_ROBOT = "r1"
_ROBOT_ID = re.compile(r"^[A-Za-z0-9_-]{1,64}$")
_TOPIC = re.compile(r"^[A-Za-z0-9_-]+(/[A-Za-z0-9_-]+)*$")


def robot_id(configured: str | None = None) -> str:
    """The robot id: ``DOMPI_ROBOT`` wins over the configured value, which wins over ``r1``."""
    robot = os.environ.get("DOMPI_ROBOT") or configured or DEFAULT_ROBOT
    check_robot(robot)
    return robot


def check_robot(robot: str) -> None:
    if not _ROBOT_ID.match(robot):
        raise ValueError(
            f"robot id {robot!r} must be 1-64 letters, digits, '_' or '-' (it is one key chunk)"
        )


def key(topic: str, robot: str | None = None) -> str:
    """The full key of ``topic`` (e.g. ``scan``, ``base/state``) for ``robot``."""
    if not _TOPIC.match(topic):
        raise ValueError(
            f"topic {topic!r} must be '/'-separated chunks of letters, digits, '_' or '-'"
        )
    robot = robot_id(robot) if robot is None else robot
    check_robot(robot)
    return f"{PREFIX}/{robot}/{topic}"


def stats_pattern(robot: str | None = None) -> str:
    """Every node's stats queryable on ``robot``: ``dompi/<robot>/stats/*``."""
    return key("stats/any", robot).rsplit("/", 1)[0] + "/*"


def every_topic(robot: str | None = None) -> str:
    """Everything published for ``robot``: ``dompi/<robot>/**``."""
    return key("any", robot).rsplit("/", 1)[0] + "/**"


def health_pattern(robot: str | None = None) -> str:
    """Every service's liveliness token on ``robot``: ``dompi/<robot>/health/*``."""
    return health_key("any", robot).rsplit("/", 1)[0] + "/*"


def health_key(service: str, robot: str | None = None) -> str:
    """Liveliness token key of a service: ``dompi/<robot>/health/<service>``."""
    return key(f"health/{service}", robot)


def topic_of(key_expr: str) -> str:
    """The topic part of a full key (``dompi/r1/base/state`` → ``base/state``)."""
    parts = str(key_expr).split("/", 2)
    if len(parts) < 3 or parts[0] != PREFIX:
        raise ValueError(f"{key_expr!r} is not a dompi key (dompi/<robot>/<topic>)")
    return parts[2]
