"""Base bridge parameters: the ``base_bridge`` section of config/params.yaml."""

from __future__ import annotations

from dataclasses import dataclass

from dompi.config import param


@dataclass(frozen=True)
class CanParams:
    interface: str = param("socketcan")    # python-can interface; env CAN_INTERFACE wins
    channel: str = param("can0")           # env CAN_CHANNEL wins; slcan: pty path or socket://
    bitrate: int = param(500_000, gt=0)
    slcan_sleep_after_open_s: float = param(0.0, ge=0.0)   # python-can's default waits 2 s
    reopen_s: float = param(1.0, gt=0.0)   # wait between attempts to (re)open the bus
    dbc: str = param("firmware/can/chassis.dbc")


@dataclass(frozen=True)
class CommandLimits:
    v_min_mps: float = param(-0.5, le=0.0)
    v_max_mps: float = param(1.0, ge=0.0)
    w_max_rps: float = param(1.5, ge=0.0)


@dataclass(frozen=True)
class BaseBridgeParams:
    can: CanParams = param(CanParams())
    limits: CommandLimits = param(CommandLimits())
    command_rate_hz: float = param(50.0, gt=0.0, le=1000.0)   # motion command frames
    cmd_timeout_s: float = param(0.25, gt=0.0)       # cmd_vel older than this => zero velocity
    feedback_timeout_s: float = param(0.2, gt=0.0)   # no chassis frame this long => silent
    state_rate_hz: float = param(10.0, gt=0.0)       # base/state publications
    mode_retry_s: float = param(0.5, gt=0.0)         # re-request CAN mode while in standby
    track_width_m: float = param(0.55, gt=0.0)       # effective skid-steer track, as the firmware's
    max_odom_step_m: float = param(0.5, gt=0.0)      # a bigger jump in one frame is a chassis reset
    imu_timeout_s: float = param(0.1, gt=0.0)        # older IMU yaw => heading from the wheels
    cmd_source: str = param("planner")               # its liveliness guards cmd_vel ("" = none)
    state_file: str = param("")                      # odometry checkpoint ("" = none): a restart keeps the odom frame
    state_max_age_s: float = param(3600.0, gt=0.0)   # an older checkpoint is ignored
