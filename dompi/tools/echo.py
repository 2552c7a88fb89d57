"""``dompi echo TOPIC``: print each live message, like ``ros2 topic echo``."""

from __future__ import annotations

import math
import sys
import time
from datetime import datetime, timezone

import numpy as np

from .. import keys
from ..msgs import Message, Record
from . import connect
from .topics import type_for


def _summary(arr: np.ndarray) -> str:
    """Arrays are summarised (a scan is 800 numbers); ``--arrays`` prints them whole."""
    head = f"<{arr.dtype.name} {'×'.join(map(str, arr.shape)) or 'scalar'}"
    if arr.size == 0:
        return head + ">"
    finite = arr[np.isfinite(arr)] if arr.dtype.kind == "f" else arr
    parts = [head]
    if finite.size:
        parts.append(f"min {finite.min():.6g} max {finite.max():.6g}")
    if finite.size != arr.size:
        parts.append(f"{arr.size - finite.size} non-finite")
    return " ".join(parts) + ">"


def format_value(value, arrays: bool, indent: str = "") -> str:
    if isinstance(value, np.ndarray):
        return np.array2string(value, threshold=sys.maxsize) if arrays else _summary(value)
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    if isinstance(value, list):
        if not value:
            return "[]"
        return "".join(f"\n{indent}- " + format_record(v, arrays, indent + "  ").lstrip()
                       for v in value)
    return repr(value) if isinstance(value, str) else str(value)


def format_stamp(stamp: float, now: float | None = None) -> str:
    """Epoch seconds as they are, then as UTC time and age: ``1765923310.12 (2026-12-16T22:15:10.120Z,
    0.03 s ago)``; a stamp of 0 is unset."""
    if not isinstance(stamp, float) or not math.isfinite(stamp) or stamp <= 0.0:
        return format_value(stamp, False)
    now = time.time() if now is None else now
    iso = datetime.fromtimestamp(stamp, timezone.utc).isoformat(timespec="milliseconds")
    return f"{stamp:.3f} ({iso.replace('+00:00', 'Z')}, {now - stamp:.2f} s ago)"


def format_record(rec: Record, arrays: bool = False, indent: str = "") -> str:
    lines = []
    for name in rec._field_specs():
        value = getattr(rec, name)
        text = format_stamp(value) if name == "stamp" else format_value(value, arrays, indent + "  ")
        lines.append(f"{indent}{name}: {text}")
    return "\n".join(lines)


def run(args) -> int:
    node = connect("echo", args, args.wait)
    if node is None:
        return 2
    msg_type = type_for(args.topic)
    seen = {"n": 0}

    def silent() -> None:
        wait_timer.cancel()                 # once
        if seen["n"] == 0:
            print(f"dompi echo: nothing on {keys.key(args.topic, node.robot)} in {args.wait:g} s "
                  f"(still listening; `dompi topics` lists what is published)", file=sys.stderr)

    def on_msg(msg: Message) -> None:
        print(f"# {type(msg).__name__}", file=sys.stdout)
        print(format_record(msg, arrays=args.arrays))
        print("---", flush=True)
        seen["n"] += 1
        if args.count and seen["n"] >= args.count:
            node.stop()

    node.subscribe(args.topic, msg_type, on_msg)
    wait_timer = node.timer(args.wait, silent)
    node.spin()
    return 0
