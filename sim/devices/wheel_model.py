"""Four DC wheel motors with encoders and an MPU6050 on a skid-steer body: the plant under the
simulated chassis. Each wheel follows duty × free speed with a first-order lag, brakes faster
when the driver is off; the gyro reads the body yaw rate plus a bias and white noise."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .firmware_core import Inputs, Outputs, Params


@dataclass
class WheelModelParams:
    time_constant_s: float = 0.06
    brake_time_constant_s: float = 0.03
    gyro_bias_rad_s: float = 0.01
    gyro_noise_rad_s: float = 0.003
    battery_v: float = 24.5


class WheelModel:
    def __init__(self, core_params: Params, params: WheelModelParams | None = None, seed: int = 0):
        self.cp = core_params
        self.p = params or WheelModelParams()
        self.rng = np.random.default_rng(seed)
        self.speed = [0.0] * 4          # rad/s, order FL RL FR RR
        self.angle = [0.0] * 4          # rad
        self.gyro_ok = True
        self.estop_button = False
        self._noise = self.rng.normal(0.0, self.p.gyro_noise_rad_s, 4096)
        self._k = 0

    def step(self, out: Outputs, dt_s: float) -> None:
        free = self.cp.max_wheel_speed_rad_s * self.p.battery_v / 24.0
        for i in range(4):
            if out.enable:
                target, tau = max(-1.0, min(1.0, out.duty[i])) * free, self.p.time_constant_s
            else:
                target, tau = 0.0, self.p.brake_time_constant_s
            self.speed[i] += (target - self.speed[i]) * min(1.0, dt_s / tau)
            self.angle[i] += self.speed[i] * dt_s

    def body_velocity(self) -> tuple[float, float]:
        r = self.cp.wheel_radius_m
        vl = 0.5 * (self.speed[0] + self.speed[1]) * r
        vr = 0.5 * (self.speed[2] + self.speed[3]) * r
        return 0.5 * (vl + vr), (vr - vl) / self.cp.track_width_m

    def fill_inputs(self, inputs: Inputs) -> None:
        scale = self.cp.counts_per_wheel_rev / (2.0 * math.pi)
        for i in range(4):
            inputs.encoder[i] = int(math.floor(self.angle[i] * scale)) & 0xFFFF
        _, w = self.body_velocity()
        self._k = (self._k + 1) % len(self._noise)
        inputs.gyro_ok = int(self.gyro_ok)
        inputs.gyro_z_rad_s = w + self.p.gyro_bias_rad_s + self._noise[self._k] if self.gyro_ok else 0.0
        inputs.battery_v = self.p.battery_v
        inputs.estop_input = int(self.estop_button)
