"""The chassis protocol from firmware/can/chassis.dbc, through cantools: the same file the
firmware's C is generated from, so the two cannot disagree. Pure functions over frames."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import can
import cantools

from dompi.config import REPO_ROOT


class FrameError(ValueError):
    """A frame with one of our identifiers that does not decode: counted and dropped."""


@dataclass(frozen=True)
class SystemState:
    vehicle_state: str     # normal / estop / exception
    control_mode: str      # standby / can
    battery_v: float
    fault_bits: int        # bit k = the k-th fault signal (firmware/core/faults.h)
    chassis_rx_errors: int
    counter: int


@dataclass(frozen=True)
class MotionState:
    v: float
    w: float
    counter: int


@dataclass(frozen=True)
class WheelTravel:
    left_mm: int           # raw int32, wraps
    right_mm: int


@dataclass(frozen=True)
class Imu:
    yaw_rate: float
    yaw: float
    gyro_ok: bool
    counter: int


Feedback = SystemState | MotionState | WheelTravel | Imu

FAULT_SIGNALS = ("fault_command_timeout", "fault_estop", "fault_battery_low", "fault_motor_stall",
                 "fault_imu", "fault_can_rx", "fault_watchdog_reset", "fault_clock", "fault_can_init")


def fault_names(bits: int) -> list[str]:
    return [name.removeprefix("fault_") for k, name in enumerate(FAULT_SIGNALS) if bits >> k & 1]


class ChassisProtocol:
    def __init__(self, dbc: str | Path = "firmware/can/chassis.dbc"):
        path = Path(dbc)
        self.db = cantools.database.load_file(str(path if path.is_absolute() else REPO_ROOT / path))
        self._m = {m.name: m for m in self.db.messages}
        self.feedback_ids = {self._m[n].frame_id: n for n in ("SystemState", "MotionState", "WheelOdometry", "Imu")}
        self.command_ids = {self._m[n].frame_id for n in ("MotionCommand", "EStop", "ControlModeRequest", "FaultClear")}

    def _frame(self, name: str, signals: dict) -> can.Message:
        m = self._m[name]
        return can.Message(arbitration_id=m.frame_id, is_extended_id=False,
                           data=m.encode(signals, strict=True))

    # ------------------------------------------------------------------ bridge -> chassis

    def motion_command(self, v_mps: float, w_rps: float, counter: int, quick_stop: bool = False) -> can.Message:
        """Velocities rounded to the wire's 1 mm/s and 1 mrad/s; ``quick_stop`` asks the chassis
        for its quick-stop deceleration (the commands' source is lost)."""
        return self._frame("MotionCommand", {"linear_velocity": round(v_mps, 3),
                                             "angular_velocity": round(w_rps, 3),
                                             "quick_stop": int(quick_stop), "counter": counter & 0xFF})

    def control_mode_request(self, mode: str = "can") -> can.Message:
        return self._frame("ControlModeRequest", {"control_mode": mode})

    def fault_clear(self, clear_faults: bool = True, release_estop: bool = False) -> can.Message:
        return self._frame("FaultClear", {"clear_faults": int(clear_faults), "release_estop": int(release_estop)})

    def estop(self) -> can.Message:
        return self._frame("EStop", {"engage": 1})

    # ------------------------------------------------------------------ chassis -> bridge

    def decode(self, msg: can.Message) -> Feedback | None:
        """Feedback from one frame; None for identifiers that are not chassis feedback;
        FrameError for a feedback identifier whose frame is malformed."""
        if msg.is_error_frame or msg.is_remote_frame or msg.is_extended_id:
            return None
        name = self.feedback_ids.get(msg.arbitration_id)
        if name is None:
            return None
        m = self._m[name]
        if len(msg.data) != m.length:
            raise FrameError(f"{name}: {len(msg.data)} data bytes, expected {m.length}")
        try:
            s = m.decode(bytes(msg.data), decode_choices=False, scaling=False)
        except (cantools.database.DecodeError, ValueError) as exc:
            raise FrameError(f"{name}: {exc}") from None
        if name == "SystemState":
            if s["vehicle_state"] > 2 or s["control_mode"] > 1:
                raise FrameError(f"SystemState: vehicle_state {s['vehicle_state']}, control_mode {s['control_mode']} out of range")
            bits = sum(int(s[n]) << k for k, n in enumerate(FAULT_SIGNALS))
            return SystemState(("normal", "estop", "exception")[s["vehicle_state"]],
                               ("standby", "can")[s["control_mode"]], s["battery_voltage"] / 10.0,
                               bits, int(s["rx_error_count"]), int(s["counter"]))
        if name == "MotionState":
            return MotionState(s["linear_velocity"] / 1000.0, s["angular_velocity"] / 1000.0, int(s["counter"]))
        if name == "WheelOdometry":
            return WheelTravel(int(s["left_travel"]), int(s["right_travel"]))
        return Imu(s["yaw_rate"] / 1000.0, s["yaw"] / 10000.0, bool(s["gyro_ok"]), int(s["counter"]))
