"""Pose from the chassis' cumulative wheel travel (int32 mm, wrapping) and IMU yaw.

Heading comes from the IMU's filtered yaw while it is fresh and the gyro is healthy, otherwise
from the wheel travel difference over the effective skid-steer track. Integration uses the
mid-point heading of each step.

A checkpoint (pose plus the chassis counters it belongs to) lets a restarted bridge continue the
same odom frame: the chassis kept counting while the bridge was down, so the first frame after the
restart closes the gap in one step. A chassis that restarted too (counters back near zero) keeps
the pose and starts counting afresh."""

from __future__ import annotations

import math

_WRAP = 1 << 32


def wrap_int32_delta(new: int, old: int) -> int:
    """new - old on an int32 counter that wraps."""
    d = (new - old) % _WRAP
    return d - _WRAP if d >= 1 << 31 else d


def wrap_angle(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class WheelOdometry:
    def __init__(self, track_width_m: float, max_step_m: float, imu_timeout_s: float):
        self.track = track_width_m
        self.max_step = max_step_m
        self.imu_timeout = imu_timeout_s
        self.x = self.y = self.theta = 0.0
        self.v = self.w = 0.0
        self.resets = 0                    # travel jumps taken as a chassis restart
        self._last: tuple[int, int] | None = None
        self._imu_yaw: float | None = None
        self._imu_stamp = -math.inf
        self._imu_yaw_at_last: float | None = None
        self._resume: dict | None = None
        self.resumed = ""                  # how the last checkpoint was taken up, for the log

    def checkpoint(self) -> dict | None:
        if self._last is None:
            return None
        return {"x": self.x, "y": self.y, "theta": self.theta, "left_mm": self._last[0],
                "right_mm": self._last[1], "imu_yaw": self._imu_yaw_at_last}

    def resume(self, state: dict, max_gap_m: float = 2.0) -> None:
        """Continue from ``state`` (a :meth:`checkpoint`) at the next travel frame."""
        self.x, self.y, self.theta = float(state["x"]), float(state["y"]), float(state["theta"])
        self._resume = dict(state, max_gap_m=max_gap_m)

    def on_imu(self, yaw: float, yaw_rate: float, gyro_ok: bool, now: float) -> None:
        if gyro_ok:
            self._imu_yaw, self._imu_stamp = yaw, now
            self.w = yaw_rate

    def on_motion(self, v: float, w: float, now: float) -> None:
        self.v = v
        if now - self._imu_stamp > self.imu_timeout:
            self.w = w

    def on_travel(self, left_mm: int, right_mm: int, now: float) -> bool:
        """Integrate one travel frame; False when it only (re)set the baseline."""
        imu_fresh = self._imu_yaw is not None and now - self._imu_stamp <= self.imu_timeout
        if self._resume is not None:
            r, self._resume = self._resume, None
            dl = wrap_int32_delta(left_mm, int(r["left_mm"])) / 1000.0
            dr = wrap_int32_delta(right_mm, int(r["right_mm"])) / 1000.0
            self._last = (left_mm, right_mm)
            self._imu_yaw_at_last = self._imu_yaw if imu_fresh else None
            if abs(dl) > r["max_gap_m"] or abs(dr) > r["max_gap_m"]:
                self.resumed = "chassis counters restarted: pose kept, counting afresh"
                self.resets += 1
                return False
            if imu_fresh and r.get("imu_yaw") is not None:
                dtheta = wrap_angle(self._imu_yaw - float(r["imu_yaw"]))
            else:
                dtheta = (dr - dl) / self.track
            self._integrate(dl, dr, dtheta)
            self.resumed = f"continued the odom frame ({0.5 * (dl + dr):+.3f} m while away)"
            return True
        if self._last is None:
            self._last = (left_mm, right_mm)
            self._imu_yaw_at_last = self._imu_yaw if imu_fresh else None
            return False
        dl = wrap_int32_delta(left_mm, self._last[0]) / 1000.0
        dr = wrap_int32_delta(right_mm, self._last[1]) / 1000.0
        self._last = (left_mm, right_mm)
        if abs(dl) > self.max_step or abs(dr) > self.max_step:
            self.resets += 1               # the chassis restarted (travel back to 0): re-baseline
            self._imu_yaw_at_last = self._imu_yaw if imu_fresh else None
            return False
        if imu_fresh and self._imu_yaw_at_last is not None:
            dtheta = wrap_angle(self._imu_yaw - self._imu_yaw_at_last)
        else:
            dtheta = (dr - dl) / self.track
        self._imu_yaw_at_last = self._imu_yaw if imu_fresh else None
        self._integrate(dl, dr, dtheta)
        return True

    def _integrate(self, dl: float, dr: float, dtheta: float) -> None:
        ds = 0.5 * (dl + dr)
        mid = self.theta + 0.5 * dtheta
        self.x += ds * math.cos(mid)
        self.y += ds * math.sin(mid)
        self.theta = wrap_angle(self.theta + dtheta)
