"""Logging for services: one readable line per event, repeated warnings throttled per cause."""

from __future__ import annotations

import logging
import os
import sys
import time


def setup(service: str, level: str = "INFO") -> logging.Logger:
    """The logger of ``service``; the first call in a process installs ``[service] LEVEL message``
    on stderr (the level from ``DOMPI_LOG``, default INFO)."""
    root = logging.getLogger()
    if not any(getattr(h, "_dompi", False) for h in root.handlers):
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("[%(name)s] %(levelname)s %(message)s"))
        handler._dompi = True  # type: ignore[attr-defined]
        root.addHandler(handler)
        root.setLevel(os.environ.get("DOMPI_LOG", level).upper())
    return logging.getLogger(service)


class Throttle:
    """Lets one message per ``period_s`` through for each cause and counts what it held back.

    Lets a flood of bad packets cost one log line every few seconds, not one per packet.
    """

    def __init__(self, logger: logging.Logger, period_s: float):
        self._logger = logger
        self._period = period_s
        self._last: dict[str, float] = {}
        self._held: dict[str, int] = {}

    def warning(self, cause: str, message: str, *, exc_info: bool = False) -> bool:
        return self.log(logging.WARNING, cause, message, exc_info=exc_info)

    def info(self, cause: str, message: str) -> bool:
        return self.log(logging.INFO, cause, message)

    def log(self, level: int, cause: str, message: str, *, exc_info: bool = False) -> bool:
        now = time.monotonic()
        last = self._last.get(cause)
        if last is not None and now - last < self._period:
            self._held[cause] = self._held.get(cause, 0) + 1
            return False
        held = self._held.pop(cause, 0)
        suffix = f" ({held} more like this since the last report)" if held else ""
        self._last[cause] = now
        self._logger.log(level, "%s%s", message, suffix, exc_info=exc_info)
        return True


class DeviceWait:
    """A device expected to come up after its service (the simulator, or a lidar plugged in
    late): until it has opened once, a failure is said once, at info ("waiting for ..."); still
    missing after ``grace_s``, or lost after it worked, each failure is a throttled warning."""

    def __init__(self, logger: logging.Logger, throttle: Throttle, cause: str, grace_s: float = 10.0):
        self._logger, self._throttle, self._cause = logger, throttle, cause
        self._grace_s = grace_s
        self._started = time.monotonic()
        self._opened = self._said = False

    def opened(self) -> None:
        self._opened = True

    def failed(self, waiting: str, warning: str) -> None:
        """``waiting``: the info line while it is expected to be absent; ``warning`` otherwise."""
        if not self._opened and time.monotonic() - self._started < self._grace_s:
            if not self._said:
                self._logger.info("%s", waiting)
                self._said = True
            return
        self._throttle.warning(self._cause, warning)
