"""The simulated chassis: differential drive with velocity and acceleration limits and lag.

The commanded velocity passes a first-order lag (time constant ``lag_s``, the motors and their
controllers) whose change per step is capped by the acceleration limits; the pose is integrated
along the step with the mid-step heading, which is exact for constant (v, ω) to second order.
A command with the quick-stop bit (the safety layer's, as on CAN) brakes at the firmware's
quick-stop ramp instead of the normal limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from dompi.config import param


@dataclass(frozen=True)
class RobotParams:
    length_m: float = param(0.60, gt=0.0)
    width_m: float = param(0.50, gt=0.0)
    max_speed_mps: float = param(1.0, gt=0.0)
    min_speed_mps: float = param(-0.5, le=0.0)
    max_yaw_rate_rps: float = param(1.5, gt=0.0)
    max_accel_mps2: float = param(1.5, gt=0.0)
    max_yaw_accel_rps2: float = param(3.0, gt=0.0)
    lag_s: float = param(0.10, ge=0.0)
    quick_stop_decel_mps2: float = param(6.0, gt=0.0)        # firmware/core/params.c: 70 rad/s² at the rim
    quick_stop_yaw_decel_rps2: float = param(20.0, gt=0.0)   # the same ramp on both sides of a 0.55 m track


class DiffDriveRobot:
    """State x, y, theta (odom frame) and the body velocity v, w actually reached."""

    def __init__(self, params: RobotParams, x=0.0, y=0.0, theta=0.0):
        self.p = params
        self.x, self.y, self.theta = float(x), float(y), float(theta)
        self.v = 0.0
        self.w = 0.0

    def step(self, v_cmd: float, w_cmd: float, dt: float, quick_stop: bool = False) -> None:
        p = self.p
        v_cmd = min(max(v_cmd, p.min_speed_mps), p.max_speed_mps)
        w_cmd = min(max(w_cmd, -p.max_yaw_rate_rps), p.max_yaw_rate_rps)
        gain = 1.0 - math.exp(-dt / p.lag_s) if p.lag_s > 0 else 1.0
        dv = (v_cmd - self.v) * gain
        dw = (w_cmd - self.w) * gain
        a, aw = p.max_accel_mps2, p.max_yaw_accel_rps2
        if quick_stop and abs(v_cmd) <= abs(self.v):
            a = max(a, p.quick_stop_decel_mps2)
        if quick_stop and abs(w_cmd) <= abs(self.w):
            aw = max(aw, p.quick_stop_yaw_decel_rps2)
        dv = min(max(dv, -a * dt), a * dt)
        dw = min(max(dw, -aw * dt), aw * dt)
        v0, w0 = self.v, self.w
        self.v, self.w = v0 + dv, w0 + dw
        v_mid, w_mid = 0.5 * (v0 + self.v), 0.5 * (w0 + self.w)
        heading = self.theta + 0.5 * w_mid * dt
        self.x += v_mid * math.cos(heading) * dt
        self.y += v_mid * math.sin(heading) * dt
        self.theta = math.atan2(math.sin(self.theta + w_mid * dt), math.cos(self.theta + w_mid * dt))

    @property
    def pose(self) -> tuple[float, float, float]:
        return self.x, self.y, self.theta
