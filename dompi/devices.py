"""Device addresses that can never work are configuration errors, refused at start with the
variable named (a retry loop cannot heal a typo); ones that may appear later (a lidar not yet
plugged in, a simulator not yet listening) are the services' to retry."""

from __future__ import annotations

import importlib
import re

from .errors import UserError

_SCHEME = re.compile(r"^([A-Za-z][A-Za-z0-9+.-]*)://")


def serial_url_schemes() -> list[str]:
    """The URL schemes pyserial has a handler for (``socket://``, ``rfc2217://``, ...)."""
    import serial.urlhandler
    from pkgutil import iter_modules

    return sorted(m.name.removeprefix("protocol_") for m in iter_modules(serial.urlhandler.__path__)
                  if m.name.startswith("protocol_"))


def check_serial_url(url: str, what: str) -> None:
    """A device path (``/dev/ttyUSB0``) or a pyserial URL whose scheme pyserial knows."""
    if not url or not url.strip():
        raise UserError(f"{what} is empty: a device path (/dev/ttyUSB0) or a URL "
                        f"(socket://127.0.0.1:PORT)")
    m = _SCHEME.match(url)
    if m is None:
        return
    scheme = m.group(1).lower()
    try:
        importlib.import_module(f"serial.urlhandler.protocol_{scheme}")
    except ImportError:
        raise UserError(f"{what}: {url!r} has an unknown serial URL scheme {scheme!r} "
                        f"(known: {', '.join(serial_url_schemes())}, or a device path)") from None


def check_can_interface(interface: str, what: str) -> None:
    """An interface python-can knows (``socketcan``, ``slcan``, ``virtual``, ...)."""
    from can.interfaces import VALID_INTERFACES

    if interface not in VALID_INTERFACES:
        raise UserError(f"{what}: unknown CAN interface {interface!r} "
                        f"(python-can knows: {', '.join(sorted(VALID_INTERFACES))})")
