"""Lidar parameters: the ``lidar`` section of config/params.yaml."""

from __future__ import annotations

from dataclasses import dataclass

from dompi.config import param


@dataclass(frozen=True)
class LidarParams:
    port: str = param("/dev/ttyUSB0")      # any pyserial URL; env LIDAR_PORT wins
    baudrate: int = param(115200, gt=0)    # A2M8; the A2M12 runs at 256000
    scan_mode: str = param("auto", choices=("auto", "express", "standard"))
    motor_pwm: int = param(660, ge=1, le=1023)
    frame_id: str = param("base_link")
    mount_x_m: float = param(0.0)          # the lidar on the robot
    mount_y_m: float = param(0.0)
    mount_yaw_rad: float = param(0.0)      # the device's 0° direction in the robot frame
    beams: int = param(0, ge=0)            # 0: as many as a revolution has samples
    range_min_m: float = param(0.15, ge=0.0)
    range_max_m: float = param(12.0, gt=0.0)
    timeout_s: float = param(1.0, gt=0.0)        # a request's answer
    data_timeout_s: float = param(1.0, gt=0.0)   # no scan bytes this long => reconnect
    retry_s: float = param(1.0, gt=0.0)          # wait between reconnect attempts
    health_retries: int = param(3, ge=1)         # resets tried on a health error
