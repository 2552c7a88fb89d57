"""ctypes binding to the firmware's portable core, compiled for the host (software in the loop).

The library is built by ``make -C firmware host-lib`` on first use, or rebuilt when a core source
or the DBC is newer; a file lock keeps parallel processes from building it twice."""

from __future__ import annotations

import ctypes
import fcntl
import subprocess
import sys
from pathlib import Path

from dompi.errors import UserError

FIRMWARE = Path(__file__).resolve().parents[2] / "firmware"
LIBRARY = FIRMWARE / "build" / "host" / "libchassis_core.so"


class Params(ctypes.Structure):
    """Mirror of chassis_params_t (firmware/core/params.h); the size is checked at load."""

    _fields_ = [(n, ctypes.c_float) for n in (
        "wheel_radius_m", "track_width_m", "counts_per_wheel_rev", "max_wheel_speed_rad_s",
        "max_linear_mps", "max_angular_rad_s", "max_wheel_accel_rad_s2", "quick_stop_rad_s2", "pid_kp", "pid_ki", "pid_kd", "pid_feedforward", "motor_time_constant_s")] + [
        ("command_stale_ms", ctypes.c_uint32), ("command_timeout_ms", ctypes.c_uint32), ("speed_window_ms", ctypes.c_uint32),
        ("stall_duty", ctypes.c_float), ("stall_speed_rad_s", ctypes.c_float),
        ("stall_time_ms", ctypes.c_uint32)] + [(n, ctypes.c_float) for n in (
        "battery_low_v", "gyro_noise_rad_s", "wheel_rate_noise_rad_s", "yaw_accel_noise_rad_s2",
        "gyro_bias_walk_rad_s")]


class Inputs(ctypes.Structure):
    _fields_ = [("encoder", ctypes.c_uint16 * 4), ("gyro_z_rad_s", ctypes.c_float),
                ("gyro_ok", ctypes.c_int), ("battery_v", ctypes.c_float), ("estop_input", ctypes.c_int)]


class Outputs(ctypes.Structure):
    _fields_ = [("duty", ctypes.c_float * 4), ("enable", ctypes.c_int)]


class Status(ctypes.Structure):
    _fields_ = [(n, ctypes.c_uint32) for n in (
        "control_mode", "faults", "motors_enabled", "rx_frames", "rx_malformed", "rx_ignored",
        "rx_rejected", "rx_counter_gaps", "tx_dropped")] + [(n, ctypes.c_float) for n in (
        "target_v_mps", "target_w_rad_s", "measured_v_mps", "measured_w_rad_s", "yaw_rad",
        "yaw_rate_rad_s", "gyro_bias_rad_s")] + [
        ("left_travel_mm", ctypes.c_int32), ("right_travel_mm", ctypes.c_int32)]

    def as_dict(self) -> dict:
        return {name: getattr(self, name) for name, _ in self._fields_}


class Frame(ctypes.Structure):
    _fields_ = [("id", ctypes.c_uint16), ("len", ctypes.c_uint8), ("data", ctypes.c_uint8 * 8)]


def _stale() -> bool:
    if not LIBRARY.exists():
        return True
    built = LIBRARY.stat().st_mtime
    sources = [*FIRMWARE.glob("core/*.[ch]"), FIRMWARE / "can" / "chassis.dbc", FIRMWARE / "Makefile"]
    return any(s.stat().st_mtime > built for s in sources)


def build() -> Path:
    LIBRARY.parent.mkdir(parents=True, exist_ok=True)
    with open(LIBRARY.parent / ".build.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if _stale():
            r = subprocess.run(["make", "-s", "-C", str(FIRMWARE), "host-lib", f"PYTHON={sys.executable}"],
                               capture_output=True, text=True)
            if r.returncode != 0:
                raise UserError(f"could not build the firmware core for the simulated base "
                                f"(make -C firmware host-lib): {r.stderr.strip().splitlines()[-1:]}")
    return LIBRARY


def load() -> ctypes.CDLL:
    lib = ctypes.CDLL(str(build()))
    lib.chassis_default_params.argtypes = [ctypes.POINTER(Params)]
    lib.chassis_init.argtypes = [ctypes.c_void_p, ctypes.POINTER(Params), ctypes.c_int, ctypes.c_uint32]
    lib.chassis_on_frame.argtypes = [ctypes.c_void_p, ctypes.POINTER(Frame), ctypes.c_uint32]
    lib.chassis_tick.argtypes = [ctypes.c_void_p, ctypes.POINTER(Inputs), ctypes.c_uint32, ctypes.POINTER(Outputs)]
    lib.chassis_pop_tx.argtypes = [ctypes.c_void_p, ctypes.POINTER(Frame)]
    lib.chassis_pop_tx.restype = ctypes.c_int
    lib.chassis_get_status.argtypes = [ctypes.c_void_p, ctypes.POINTER(Status)]
    for name in ("chassis_sizeof", "chassis_params_sizeof", "chassis_status_sizeof"):
        getattr(lib, name).restype = ctypes.c_size_t
    for cls, fn in ((Params, "chassis_params_sizeof"), (Status, "chassis_status_sizeof")):
        if ctypes.sizeof(cls) != getattr(lib, fn)():
            raise RuntimeError(f"{cls.__name__} does not match the C struct: rebuild the binding")
    return lib


class FirmwareCore:
    """One chassis controller instance: frames in, a 1 ms tick, frames out."""

    _lib: ctypes.CDLL | None = None

    def __init__(self, params: Params | None = None, watchdog_reset: bool = False):
        if FirmwareCore._lib is None:
            FirmwareCore._lib = load()
        self.lib = FirmwareCore._lib
        self.params = params or self.default_params()
        self._state = ctypes.create_string_buffer(self.lib.chassis_sizeof())
        self.now_ms = 0
        self.lib.chassis_init(self._state, ctypes.byref(self.params), int(watchdog_reset), 0)
        self._frame = Frame()
        self._status = Status()

    @classmethod
    def default_params(cls) -> Params:
        if cls._lib is None:
            cls._lib = load()
        p = Params()
        cls._lib.chassis_default_params(ctypes.byref(p))
        return p

    def on_frame(self, can_id: int, data: bytes) -> None:
        f = Frame(id=can_id & 0x7FF, len=min(len(data), 15))
        for i, b in enumerate(data[:8]):
            f.data[i] = b
        self.lib.chassis_on_frame(self._state, ctypes.byref(f), self.now_ms & 0xFFFFFFFF)

    def tick(self, inputs: Inputs, outputs: Outputs) -> None:
        self.lib.chassis_tick(self._state, ctypes.byref(inputs), self.now_ms & 0xFFFFFFFF, ctypes.byref(outputs))
        self.now_ms += 1

    def pop_tx(self) -> tuple[int, bytes] | None:
        if not self.lib.chassis_pop_tx(self._state, ctypes.byref(self._frame)):
            return None
        return self._frame.id, bytes(self._frame.data[: self._frame.len])

    def status(self) -> Status:
        self.lib.chassis_get_status(self._state, ctypes.byref(self._status))
        return self._status
