"""The cross-built firmware boots on an emulated STM32F4 and reaches its control loop.

QEMU's ``netduinoplus2`` is an STM32F405 (the F407's die without Ethernet) whose Cortex-M4, NVIC,
SysTick, flash and RAM are modelled; its RCC, PWR, flash interface, IWDG, bxCAN, I²C, GPIO and
TIM1 are not: reads return 0 and writes are dropped (QEMU logs each access to an "unimplemented
device"; the IWDG's page goes by the name of its neighbour, I2S2ext).
So the crystal never reports ready, bxCAN never acknowledges init mode, the gyro never answers and
the e-stop input reads pressed. That is the board with a dead crystal and no CAN bus, which is
what this test proves the firmware survives: every wait on those flags is bounded, the loop is
reached on the 16 MHz HSI, ``chassis_tick`` runs again and again, and the core's state records
FAULT_CLOCK and FAULT_CAN_INIT (read over QEMU's GDB stub with gdb-multiarch). It does not prove
the clock tree, the CAN bit timing, the watchdog's timeout or any pin: QEMU has none of them.

QEMU runs with ``-icount`` so the firmware's SysTick milliseconds follow executed instructions,
not the host's speed; QEMU clocks SysTick at its fixed 168 MHz whatever the (unmodelled) RCC
says, so a firmware millisecond programmed for the HSI is 16/168 of an emulated one.
"""

from __future__ import annotations

import re
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest

FIRMWARE = Path(__file__).resolve().parents[2] / "firmware"
ELF = FIRMWARE / "build" / "arm" / "chassis.elf"

FAULT_ESTOP, FAULT_IMU, FAULT_CLOCK, FAULT_CAN_INIT = 1 << 1, 1 << 4, 1 << 7, 1 << 8
NOT_MODELLED = {"RCC", "CAN1", "I2C1", "GPIOC"}        # each must be seen as unimplemented
TICKS = 100

pytestmark = pytest.mark.timeout(240)


def faults_h() -> dict[str, int]:
    """The fault bits as firmware/core/faults.h defines them (the test reads, not restates)."""
    text = (FIRMWARE / "core" / "faults.h").read_text()
    return {m[1]: 1 << int(m[2]) for m in re.finditer(r"#define (FAULT_\w+)\s+\(1u << (\d+)\)", text)}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def elf() -> Path:
    for tool in ("arm-none-eabi-gcc", "qemu-system-arm", "gdb-multiarch"):
        assert shutil.which(tool), f"{tool} missing: run scripts/install-system-deps"
    r = subprocess.run(["make", "-C", str(FIRMWARE), "all", f"PYTHON={sys.executable}"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    return ELF


def test_the_firmware_reaches_its_control_loop_with_clock_and_can_faults(elf, tmp_path):
    bits = faults_h()
    assert (bits["FAULT_ESTOP"], bits["FAULT_IMU"], bits["FAULT_CLOCK"], bits["FAULT_CAN_INIT"]) \
        == (FAULT_ESTOP, FAULT_IMU, FAULT_CLOCK, FAULT_CAN_INIT)
    port = free_port()
    unimp = tmp_path / "unimplemented.log"
    qemu = subprocess.Popen(
        ["qemu-system-arm", "-M", "netduinoplus2", "-kernel", str(elf), "-nographic",
         "-monitor", "none", "-serial", "none", "-icount", "shift=0",
         "-S", "-gdb", f"tcp:127.0.0.1:{port}", "-d", "unimp", "-D", str(unimp)],
        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    script = tmp_path / "boot.gdb"
    script.write_text("\n".join([
        "set pagination off", "set confirm off",
        f"target remote 127.0.0.1:{port}",
        "break chassis_tick",
        "continue",
        "printf \"FIRST %u\\n\", 'systick.c'::ms",
        f"ignore 1 {TICKS - 1}",
        "continue",
        "info breakpoints",
        "printf \"STATE latched=%u board=%u ms=%u\\n\", core.latched_faults, core.board_faults, "
        "'systick.c'::ms",
        "kill", ""]))
    try:
        gdb = subprocess.run(["gdb-multiarch", "-q", "-batch", "-x", str(script), str(elf)],
                             capture_output=True, text=True, timeout=180)
    finally:
        qemu.kill()
        qemu.wait(timeout=30)
    out = gdb.stdout + gdb.stderr
    first = re.search(r"FIRST (\d+)", out)
    assert first, f"the firmware never called chassis_tick:\n{out[-3000:]}"
    hits = re.search(r"breakpoint already hit (\d+) times?", out)
    assert hits and int(hits.group(1)) >= TICKS, out[-3000:]
    state = re.search(r"STATE latched=(\d+) board=(\d+) ms=(\d+)", out)
    assert state, out[-3000:]
    latched, board, ms = (int(g) for g in state.groups())
    assert board == FAULT_CLOCK | FAULT_CAN_INIT, f"board faults {board:#x}"
    assert latched & (FAULT_CLOCK | FAULT_CAN_INIT) == FAULT_CLOCK | FAULT_CAN_INIT
    # the HSE timeout (100 ms) and one CAN init timeout (10 ms) are the boot; nothing hangs
    first_ms = int(first.group(1))
    assert 100 <= first_ms < 500, first_ms
    # the loop keeps its 1 kHz pace while it retries CAN (a 1 ms bounded try every 100 ms)
    assert TICKS - 1 <= ms - first_ms <= 1.1 * TICKS, (first_ms, ms)
    seen = {m[1] for m in re.finditer(r"^(\w+): unimplemented device", unimp.read_text(), re.M)}
    assert NOT_MODELLED <= seen, f"QEMU modelled more than this test assumes: {NOT_MODELLED - seen}"
    print(f"reset to the first chassis_tick: {first_ms} firmware ms "
          f"({first_ms * 16 / 168:.1f} ms emulated); {hits.group(1)} ticks by {ms} ms; "
          f"faults {latched:#x}; not modelled by QEMU: {', '.join(sorted(seen))}")
