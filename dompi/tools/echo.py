"""``dompi echo TOPIC``: print each live message, like ``ros2 topic echo``."""

from __future__ import annotations

import math
import sys

import numpy as np

from ..msgs import Message, Record
from ..node import Node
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


def format_record(rec: Record, arrays: bool = False, indent: str = "") -> str:
    lines = []
    for name in rec._field_specs():
        lines.append(f"{indent}{name}: {format_value(getattr(rec, name), arrays, indent + '  ')}")
    return "\n".join(lines)


def run(args) -> int:
    node = Node("echo", robot=args.robot, router=args.router)
    msg_type = type_for(args.topic)
    seen = {"n": 0}

    def on_msg(msg: Message) -> None:
        print(f"# {type(msg).__name__}", file=sys.stdout)
        print(format_record(msg, arrays=args.arrays))
        print("---", flush=True)
        seen["n"] += 1
        if args.count and seen["n"] >= args.count:
            node.stop()

    node.subscribe(args.topic, msg_type, on_msg)
    node.spin()
    return 0
