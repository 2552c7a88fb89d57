"""The bridge's logic without Zenoh or a bus: what to send, what a received frame means, and
how healthy the link is. The service feeds it frames and clock readings."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import can

from dompi.msgs import BaseState, Odometry
from dompi.pose_history import PoseHistory

from .odometry import WheelOdometry
from .params import BaseBridgeParams
from .protocol import ChassisProtocol, FrameError, Imu, MotionState, SystemState, WheelTravel

# SocketCAN error-frame classes (linux/can/error.h), carried in the error frame's identifier.
CAN_ERR_CRTL = 0x004       # controller problems; data[1] says which
CAN_ERR_BUSOFF = 0x040
CAN_ERR_RESTARTED = 0x100
CAN_ERR_CRTL_RX_PASSIVE = 0x10
CAN_ERR_CRTL_TX_PASSIVE = 0x20


@dataclass
class BridgeCounters:
    rx_frames: int = 0
    rx_malformed: int = 0      # our feedback identifiers that did not decode
    rx_foreign: int = 0        # identifiers that are not chassis feedback
    error_frames: int = 0
    bus_off_events: int = 0
    tx_frames: int = 0
    tx_errors: int = 0
    bus_reopens: int = 0
    stale_commands: int = 0    # command periods sent as zero because cmd_vel was old
    mode_requests: int = 0
    source_losses: int = 0     # the cmd_vel publisher's liveliness token vanished
    cmd_without_source: int = 0  # cmd_vel dropped: its configured source was not alive
    odom_resets: int = 0
    last_error: str = field(default="")


class BaseBridge:
    """``safety`` (a ``dompi.safety.SafetyLayer``, or None) limits every command before it is
    packed: the last hop before CAN."""

    def __init__(self, params: BaseBridgeParams, protocol: ChassisProtocol | None = None,
                 safety=None):
        self.p = params
        self.safety = safety
        self.decision = None               # the safety layer's verdict on the latest command
        self.last_sent: tuple | None = None
        self.poses = PoseHistory(2.0)      # odometry by stamp: where the robot was at each scan
        self.protocol = protocol or ChassisProtocol(params.can.dbc)
        self.counters = BridgeCounters()
        self.odometry = WheelOdometry(params.track_width_m, params.max_odom_step_m, params.imu_timeout_s)
        self._cmd = (0.0, 0.0)
        self._cmd_time = -math.inf
        # None: any publisher's cmd_vel counts; else only while the source's token is alive
        self.source_alive: bool | None = False if params.cmd_source else None
        self._counter = 0
        self._last_feedback = -math.inf
        self._last_mode_request = -math.inf
        self._bus_open = False
        self._error_state = ""          # "", "error_passive" or "bus_off"
        self._error_time = -math.inf
        self.system: SystemState | None = None

    # ------------------------------------------------------------------ commands out

    def on_cmd_vel(self, v: float, w: float, now: float) -> bool:
        """Take a command; False (dropped, counted) while the configured source is not alive:
        a command from anyone but the planner is not one (with the secure profile's access
        control, nobody else can put cmd_vel or declare the planner's token)."""
        if self.source_alive is False:
            self.counters.cmd_without_source += 1
            return False
        self._cmd = (v, w)
        self._cmd_time = now
        return True

    def source_found(self) -> None:
        if self.source_alive is not None:
            self.source_alive = True

    def source_lost(self) -> None:
        """The cmd_vel publisher died: its last command is void now, not after the timeout."""
        self._cmd_time = -math.inf
        self.counters.source_losses += 1
        if self.source_alive is not None:
            self.source_alive = False

    def clamped(self, v: float, w: float) -> tuple[float, float]:
        lim = self.p.limits
        return min(max(v, lim.v_min_mps), lim.v_max_mps), min(max(w, -lim.w_max_rps), lim.w_max_rps)

    def _command(self, now: float, wall: float | None) -> tuple[float, float, bool, bool]:
        """(v, ω, quick_stop, stale) for now: the latest cmd_vel if fresh, clamped, then limited
        by the safety layer (``wall``: now on the scans' clock, time.time())."""
        stale = now - self._cmd_time > self.p.cmd_timeout_s
        # no fresh command (timed out, or its source died): stop at the quick-stop rate
        v, w = (0.0, 0.0) if stale else self.clamped(*self._cmd)
        if self.safety is None:
            return v, w, stale, stale
        o = self.odometry
        d = self.decision = self.safety.limit(v, w, time.time() if wall is None else wall,
                                              pose=self.pose(), velocity=(o.v, o.w))
        return d.v, d.w, d.quick_stop or stale, stale

    def pose(self) -> tuple | None:
        """The odometry pose, once there is any (the frame scans are placed in)."""
        o = self.odometry
        return (o.x, o.y, o.theta) if len(self.poses.stamps) else None

    def _pack(self, v: float, w: float, quick_stop: bool) -> can.Message:
        frame = self.protocol.motion_command(v, w, self._counter, quick_stop=quick_stop)
        self._counter = (self._counter + 1) & 0xFF
        self.last_sent = (v, w, quick_stop)
        return frame

    def command_frame(self, now: float, wall: float | None = None) -> can.Message:
        """The motion command for this period."""
        v, w, quick_stop, stale = self._command(now, wall)
        if stale and self._cmd_time > -math.inf:
            self.counters.stale_commands += 1
        return self._pack(v, w, quick_stop)

    def on_scan(self, scan, now: float, wall: float | None = None) -> can.Message | None:
        """A new scan into the safety layer; the command frame to send at once when the scan
        changes what may be sent (no waiting for the next period), else None."""
        if self.safety is None:
            return None
        self.safety.on_scan(scan, self.poses.at(scan.stamp))
        v, w, quick_stop, _ = self._command(now, wall)
        if self.last_sent is not None and abs(v - self.last_sent[0]) < 1e-3 \
                and abs(w - self.last_sent[1]) < 1e-3 and quick_stop == self.last_sent[2]:
            return None
        return self._pack(v, w, quick_stop)

    def on_tracks(self, tracks, stamp: float) -> None:
        if self.safety is not None:
            self.safety.on_tracks(tracks, stamp)

    def startup_frames(self, now: float) -> list[can.Message]:
        """Take control: CAN mode, then clear latched faults (never the e-stop)."""
        self._last_mode_request = now
        self.counters.mode_requests += 1
        return [self.protocol.control_mode_request("can"), self.protocol.fault_clear(True, False)]

    def maintenance_frames(self, now: float) -> list[can.Message]:
        """Re-take control when the chassis reports standby (it restarted or was switched)."""
        if self.system is not None and self.system.control_mode != "can" \
                and now - self._last_mode_request >= self.p.mode_retry_s:
            return self.startup_frames(now)
        return []

    # ------------------------------------------------------------------ feedback in

    def on_frame(self, msg: can.Message, now: float) -> Odometry | None:
        """Account for one received frame; an Odometry when it advanced the pose."""
        self.counters.rx_frames += 1
        if msg.is_error_frame:
            self._on_error_frame(msg, now)
            return None
        try:
            fb = self.protocol.decode(msg)
        except FrameError as exc:
            self.counters.rx_malformed += 1
            self.counters.last_error = str(exc)
            return None
        if fb is None:
            self.counters.rx_foreign += 1
            return None
        self._last_feedback = now
        if self._error_state == "error_passive" and now - self._error_time > 1.0:
            self._error_state = ""
        if isinstance(fb, SystemState):
            self.system = fb
        elif isinstance(fb, MotionState):
            self.odometry.on_motion(fb.v, fb.w, now)
        elif isinstance(fb, Imu):
            self.odometry.on_imu(fb.yaw, fb.yaw_rate, fb.gyro_ok, now)
        elif isinstance(fb, WheelTravel):
            resets = self.odometry.resets
            moved = self.odometry.on_travel(fb.left_mm, fb.right_mm, now)
            self.counters.odom_resets += self.odometry.resets - resets
            if moved:
                o = self.odometry
                stamp = msg.timestamp or time.time()
                self.poses.add(stamp, (o.x, o.y, o.theta))
                return Odometry(stamp=stamp, x=o.x, y=o.y, theta=o.theta, v=o.v, w=o.w)
        return None

    def _on_error_frame(self, msg: can.Message, now: float) -> None:
        self.counters.error_frames += 1
        cls = msg.arbitration_id
        data = bytes(msg.data) + bytes(8)
        if cls & CAN_ERR_BUSOFF:
            self.counters.bus_off_events += 1
            self._error_state, self._error_time = "bus_off", now
        elif cls & CAN_ERR_RESTARTED:
            self._error_state = ""
        elif cls & CAN_ERR_CRTL and data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE):
            self._error_state, self._error_time = "error_passive", now
        self.counters.last_error = f"error frame class 0x{cls:03x}"

    # ------------------------------------------------------------------ link

    def set_bus_open(self, is_open: bool) -> None:
        if is_open and not self._bus_open:
            self._error_state = ""
        self._bus_open = is_open

    def bus_needs_reopen(self) -> bool:
        return self._error_state == "bus_off"

    def link(self, now: float) -> str:
        if not self._bus_open:
            return "down"
        if self._error_state:
            return self._error_state
        if now - self._last_feedback > self.p.feedback_timeout_s:
            return "silent"
        return "ok"

    def base_state(self, now: float) -> BaseState:
        s = self.system
        link = self.link(now)
        fresh = s is not None and link in ("ok", "error_passive")
        return BaseState(
            control_mode=s.control_mode if fresh else "unknown",
            estop=bool(s and s.vehicle_state == "estop"),
            fault_bits=s.fault_bits if s else 0,
            battery_v=min(max(s.battery_v, 0.0), 100.0) if s else 0.0,
            can_link=link,
            rx_errors=self.counters.rx_malformed + self.counters.error_frames,
            tx_errors=self.counters.tx_errors,
        )
