"""The firmware builds both ways: host unit tests under ASan/UBSan pass, and the STM32F407 image
cross-compiles with arm-none-eabi-gcc (CI installs gcc-arm-none-eabi; see scripts/)."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

FIRMWARE = Path(__file__).resolve().parents[2] / "firmware"


def make(*targets: str) -> subprocess.CompletedProcess:
    return subprocess.run(["make", "-C", str(FIRMWARE), *targets, f"PYTHON={sys.executable}"],
                          capture_output=True, text=True, timeout=300)


def test_host_unit_tests_pass_under_sanitizers():
    r = make("test")
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    dry = subprocess.run(["make", "-n", "-B", "-C", str(FIRMWARE), "build/host/test_core",
                          f"PYTHON={sys.executable}"], capture_output=True, text=True)
    assert "-fsanitize=address,undefined" in dry.stdout
    summary = re.search(r"(\d+) checks, (\d+) failed", r.stdout)
    assert summary and int(summary.group(2)) == 0 and int(summary.group(1)) > 1000
    assert "random_and_mutated_frames" in r.stdout and "FAILED" not in r.stdout


def test_cross_build_fits_the_stm32f407():
    assert shutil.which("arm-none-eabi-gcc"), \
        "arm-none-eabi-gcc missing: run scripts/install-system-deps (Debian gcc-arm-none-eabi)"
    r = make("all")
    assert r.returncode == 0, r.stderr[-3000:]
    elf = FIRMWARE / "build" / "arm" / "chassis.elf"
    assert elf.exists() and (FIRMWARE / "build" / "arm" / "chassis.bin").stat().st_size > 1000
    m = re.search(r"flash (\d+) B .* RAM (\d+) B", r.stdout)
    assert m, r.stdout
    flash, ram = int(m.group(1)), int(m.group(2))
    assert flash < 1024 * 1024 and ram < 128 * 1024
    # the vector table leads the image: initial stack at the top of SRAM, reset handler in flash
    words = (FIRMWARE / "build" / "arm" / "chassis.bin").read_bytes()[:8]
    sp, reset = int.from_bytes(words[:4], "little"), int.from_bytes(words[4:], "little")
    assert sp == 0x2002_0000
    assert 0x0800_0000 <= reset < 0x0810_0000 and reset & 1  # Thumb bit
