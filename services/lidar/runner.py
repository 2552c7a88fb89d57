"""The device session, kept alive: connect, take the device through stop → reset → health →
info → motor → scan, stream revolutions, and on any failure (unplugged, silent, unhealthy) say so
in one line, release the port and start again. Runs on its own thread."""

from __future__ import annotations

import threading
import time
from dataclasses import asdict
from typing import Callable

from dompi.logs import DeviceWait, Throttle

from dompi import rplidar as P
from .driver import LidarError, RplidarDriver
from .params import LidarParams
from .stream import ExpressStream, Revolution, StandardStream, StreamCounters


class LidarRunner:
    def __init__(self, p: LidarParams, port: str, on_revolution: Callable[[Revolution, float, float], None],
                 log, throttle_s: float = 5.0):
        self.p = p
        self.port = port
        self.on_revolution = on_revolution
        self.log = log
        self._throttle = Throttle(log, throttle_s)
        self._device = DeviceWait(log, self._throttle, "session")
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="rplidar", daemon=True)
        self.sessions = 0
        self.failures = 0
        self.health_warnings = 0
        self.health_errors = 0
        self.mode = ""
        self.info: P.DeviceInfo | None = None
        self._done = StreamCounters()          # counters of the finished sessions
        self._stream: StandardStream | ExpressStream | None = None
        self._driver: RplidarDriver | None = None

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=3.0)

    def counters(self) -> dict:
        total = asdict(self._done)
        if self._stream is not None:
            for k, v in asdict(self._stream.counters).items():
                total[k] += v
        total.update(sessions=self.sessions, failures=self.failures, mode=self.mode,
                     health_warnings=self.health_warnings, health_errors=self.health_errors,
                     descriptor_junk_bytes=self._driver.skipped_bytes if self._driver else 0)
        return total

    # ------------------------------------------------------------------ the loop

    def _run(self) -> None:
        while not self._stop.is_set():
            driver = RplidarDriver(self.port, self.p.baudrate, self.p.timeout_s, self.p.motor_pwm)
            self._driver = driver
            try:
                self._session(driver)
            except LidarError as exc:
                self.failures += 1
                every = f"retrying every {self.p.retry_s:g} s"
                self._device.failed(f"waiting for the RPLIDAR on {self.port} ({exc}); {every}",
                                    f"RPLIDAR on {self.port}: {exc}; {every}")
            finally:
                driver.shutdown()
                self._retire_stream()
            self._stop.wait(self.p.retry_s)

    def _retire_stream(self) -> None:
        s, self._stream = self._stream, None
        if s is not None:
            for k, v in asdict(s.counters).items():
                setattr(self._done, k, getattr(self._done, k) + v)

    def _check_health(self, d: RplidarDriver) -> None:
        for attempt in range(1, self.p.health_retries + 1):
            h = d.health()
            if h.status == P.HEALTH_GOOD:
                return
            if h.status == P.HEALTH_WARNING:
                self.health_warnings += 1
                self._throttle.warning("health-warning", f"RPLIDAR health warning (code 0x{h.error_code:04x}); scanning anyway")
                return
            self.health_errors += 1
            self.log.error("RPLIDAR health error (code 0x%04x); reset %d of %d", h.error_code, attempt,
                           self.p.health_retries)
            d.reset()
            time.sleep(0.1)
        raise LidarError(f"health error persists after {self.p.health_retries} resets")

    def _session(self, d: RplidarDriver) -> None:
        d.open()
        d.stop()
        d.reset()
        self._check_health(d)
        info = d.info()
        if info != self.info:
            self.log.info("RPLIDAR model 0x%02x firmware %d.%02d hardware %d serial %s", info.model,
                          info.firmware[0], info.firmware[1], info.hardware, info.serial)
            self.info = info
        d.detect_accessory_board()
        d.motor(True)
        express = self.p.scan_mode == "express" or (self.p.scan_mode == "auto" and info.supports_express)
        self._stream = ExpressStream() if express else StandardStream()
        d.start_scan(express)
        self.mode = "express" if express else "standard"
        self.sessions += 1
        self._device.opened()
        self.log.info("RPLIDAR scanning (%s mode) on %s", self.mode, self.port)
        last_data = time.monotonic()
        rev_start = None
        min_read = P.CAPSULE_BYTES if express else 10 * P.NODE_BYTES    # ~4 ms of samples
        while not self._stop.is_set():
            chunk = d.read_available(min_read)
            now = time.monotonic()
            if not chunk:
                if now - last_data > self.p.data_timeout_s:
                    raise LidarError(f"no scan data for {self.p.data_timeout_s:g} s")
                continue
            last_data = now
            wall = time.time()
            revs = self._stream.feed(chunk)
            # stamped with when each revolution's last sample was measured: the samples that
            # came after it are this many sample periods later (express mode holds a capsule)
            later = self._stream.pending_samples() + sum(len(r.angle_deg) for r in revs)
            for rev in revs:
                later -= len(rev.angle_deg)
                scan_time = (now - rev_start) if rev_start is not None else 0.0
                rev_start = now
                scan_time = min(max(scan_time, 0.0), 10.0)
                period = (scan_time / len(rev.angle_deg) if scan_time > 0 and len(rev.angle_deg)
                          else 0.0)
                self.on_revolution(rev, wall - later * period, scan_time)
