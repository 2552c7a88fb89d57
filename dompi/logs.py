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
        now = time.monotonic()
        last = self._last.get(cause)
        if last is not None and now - last < self._period:
            self._held[cause] = self._held.get(cause, 0) + 1
            return False
        held = self._held.pop(cause, 0)
        suffix = f" ({held} more like this since the last report)" if held else ""
        self._last[cause] = now
        self._logger.warning("%s%s", message, suffix, exc_info=exc_info)
        return True
