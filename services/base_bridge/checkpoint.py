"""The odometry checkpoint on disk: written atomically a few times a second, read once at start,
so a restarted bridge continues the odom frame (see odometry.WheelOdometry.resume)."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path


class CheckpointError(Exception):
    """A checkpoint that exists but cannot be used; the message says why."""


def load(path: Path, max_age_s: float) -> dict | None:
    """The saved state, or None when there is none or it is older than ``max_age_s``."""
    if not path.exists():
        return None
    try:
        state = json.loads(path.read_text())
        age = time.time() - float(state["time"])
        for key in ("x", "y", "theta", "left_mm", "right_mm"):
            float(state[key])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise CheckpointError(f"odometry checkpoint {path} unreadable ({exc})") from None
    return state if age <= max_age_s else None


def save(path: Path, state: dict) -> None:
    """Write-then-rename: a reader never sees half a file. Raises OSError."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp.write_text(json.dumps(dict(state, time=time.time())))
    os.replace(tmp, path)
