"""One protocol, two implementations: cantools on the DBC (Python) and the C that cantools
generates from it (firmware) give the same bytes for the same values, for every message."""

from __future__ import annotations

import random
import subprocess
import sys
from pathlib import Path

import cantools
import pytest

FIRMWARE = Path(__file__).resolve().parents[2] / "firmware"
DB = cantools.database.load_file(str(FIRMWARE / "can" / "chassis.dbc"))


@pytest.fixture(scope="module")
def pack_tool() -> Path:
    r = subprocess.run(["make", "-s", "-C", str(FIRMWARE), "pack-tool", f"PYTHON={sys.executable}"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return FIRMWARE / "build" / "host" / "pack_tool"


def raw_range(sig) -> tuple[int, int]:
    if sig.is_signed:
        return -(1 << (sig.length - 1)), (1 << (sig.length - 1)) - 1
    return 0, (1 << sig.length) - 1


def cases(rng: random.Random, per_message: int = 200):
    """Random raw values per signal, plus each signal's extremes and zero."""
    for msg in DB.messages:
        rows = []
        for k in range(per_message):
            row = {}
            for sig in msg.signals:
                lo, hi = raw_range(sig)
                row[sig.name] = (lo, hi, 0)[k] if k < 3 else rng.randint(lo, hi)
            rows.append(row)
        yield msg, rows


def test_every_message_packs_identically(pack_tool):
    rng = random.Random(7)
    lines, expected = [], []
    for msg, rows in cases(rng):
        for row in rows:
            lines.append(msg.name + " " + " ".join(f"{k}={v}" for k, v in row.items()))
            expected.append(msg.encode(row, scaling=False, strict=False).hex())
    out = subprocess.run([str(pack_tool)], input="\n".join(lines) + "\n", capture_output=True,
                         text=True, timeout=60, check=True).stdout.split()
    assert len(out) == len(expected)
    mismatches = [(lines[i], out[i], expected[i]) for i in range(len(out)) if out[i] != expected[i]]
    assert not mismatches, mismatches[:5]
    assert {line.split()[0] for line in lines} == {m.name for m in DB.messages}


def test_physical_scaling_is_the_documented_units(pack_tool):
    """0.5 m/s is 500 mm/s and −0.25 rad/s is −250 mrad/s on the wire, both sides."""
    py = DB.encode_message("MotionCommand", {"linear_velocity": 0.5, "angular_velocity": -0.25,
                                             "quick_stop": 0, "counter": 3})
    c = subprocess.run([str(pack_tool)], input="MotionCommand linear_velocity=500 angular_velocity=-250 counter=3\n",
                       capture_output=True, text=True, check=True).stdout.strip()
    assert py.hex() == c == "01f4ff0600000003"
    odo = DB.get_message_by_name("WheelOdometry")
    assert odo.decode(bytes.fromhex("000003e8fffffc18"))["left_travel"] == pytest.approx(1.0)
    assert odo.decode(bytes.fromhex("000003e8fffffc18"))["right_travel"] == pytest.approx(-1.0)
