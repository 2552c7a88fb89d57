"""An RPLIDAR A2 on the wire: the device side of the serial protocol, fed with ranges from the
sim's lidar model (or a fixed room when no world drives it), at real timing.

It answers GET_INFO, GET_HEALTH, GET_SAMPLERATE and GET_ACC_BOARD_FLAG, takes SET_MOTOR_PWM,
STOP and RESET (with the boot banner a real one prints), and streams SCAN (5-byte nodes, 2000
samples/s) or EXPRESS_SCAN (84-byte capsules, 8000 samples/s) as the head turns at ~10 Hz: each
sample is measured when the head points at it, so a moving scene skews as it does on the robot.
The motor is never exactly at 10 Hz, so the sample grid drifts from one revolution to the next.
Faults on demand: corrupted bytes, a dropped connection (or an unplugged pty), a health error.

    python -m sim.devices.rplidar --pty /tmp/rplidar      # or --tcp 127.0.0.1:PORT
"""

from __future__ import annotations

import argparse
import collections
import logging
import math
import signal
import struct
import sys
import threading
import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from dompi import logs
from dompi import rplidar as P
from sim.lidar import cast_rays

from .serial_endpoint import SerialEndpoint, parse_tcp

log = logging.getLogger("sim.rplidar")

BANNER = b"RP LIDAR System.\r\nFirmware Ver 1.29 - rc9, HW Ver 7\r\nModel: 44\r\n"


class RangeSource(Protocol):
    def ranges(self, angles_rad: np.ndarray, t: float) -> np.ndarray:
        """Metres along each lidar-frame angle (counter-clockwise) at wall time ``t``; inf = none."""


class FixedRoom:
    """A 10 × 8 m room with a shelf and a pillar around the lidar: what the emulator sees alone."""

    def __init__(self):
        w, h = 5.0, 4.0
        box = [(1.5, 0.8, 2.5, 1.6)]
        segs = [(-w, -h, w, -h), (w, -h, w, h), (w, h, -w, h), (-w, h, -w, -h)]
        for x0, y0, x1, y1 in box:
            segs += [(x0, y0, x1, y0), (x1, y0, x1, y1), (x1, y1, x0, y1), (x0, y1, x0, y0)]
        self.segments = np.array(segs, float)
        self.circles = np.array([[-2.0, 1.5, 0.25]])
        self.peds = np.zeros((0, 3))

    def ranges(self, angles_rad: np.ndarray, t: float) -> np.ndarray:
        d, _ = cast_rays(0.0, 0.0, angles_rad.astype(float), self.segments, self.circles, self.peds)
        return d


@dataclass
class EmulatorParams:
    rate_hz: float = 10.0
    speed_error: float = 0.0007        # the motor turns this fraction faster than rate_hz
    standard_sps: int = 2000
    express_sps: int = 8000
    range_max_m: float = 12.0
    range_min_m: float = 0.15
    accessory_board: bool = True       # A2: motor PWM through the accessory board (else DTR)
    spin_up_s: float = 0.3
    firmware: tuple[int, int] = (1, 29)
    model: int = 0x2C
    hardware: int = 7


@dataclass
class GivenRevolution:
    """What the emulator was told for one revolution, before quantisation (for the tests)."""
    index: int
    angle_deg: np.ndarray
    dist_mm: np.ndarray                # 0 = no return


class RplidarEmulator:
    def __init__(self, source: RangeSource | None = None, params: EmulatorParams | None = None,
                 serial_hex: str = "5AA5C0DEF00DBEEF0123456789ABCDEF", seed: int = 0):
        self.p = params or EmulatorParams()
        self.source = source or FixedRoom()
        self.info = P.DeviceInfo(self.p.model, self.p.firmware, self.p.hardware, serial_hex)
        self.health = P.Health(P.HEALTH_GOOD, 0)
        self._health_resets_left = 0
        self.rng = np.random.default_rng(seed)
        self.endpoint = SerialEndpoint(self._on_bytes, self._on_connect, name="rplidar")
        self.counters = collections.Counter()
        self.given: collections.deque[GivenRevolution] = collections.deque(maxlen=64)
        self._lock = threading.RLock()
        self._rx = bytearray()
        self._mode: str | None = None          # None, "standard" or "express"
        self._pwm = 0
        self._motor_since = 0.0
        self._corrupt = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="rplidar-stream", daemon=True)
        self._rev_index = 0
        self._rev_angles: list[np.ndarray] = []
        self._rev_dists: list[np.ndarray] = []
        self.source.ranges(np.zeros(1), time.time())      # compile the ray caster before timing matters

    # ------------------------------------------------------------------ serving

    def serve_tcp(self, host: str = "127.0.0.1", port: int = 0) -> str:
        url = self.endpoint.serve_tcp(host, port)
        self._thread.start()
        return url

    def serve_pty(self, link: str) -> str:
        url = self.endpoint.serve_pty(link)
        self._thread.start()
        return url

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=1.0)
        self.endpoint.close()

    # ------------------------------------------------------------------ faults

    def inject_corruption(self, n_bytes: int = 12) -> None:
        """Flip bits in the next ``n_bytes`` streamed bytes."""
        with self._lock:
            self._corrupt += n_bytes

    def drop_connection(self, down_s: float = 0.5) -> None:
        """TCP: close the driver's connection; pty: unplug and plug back after ``down_s``."""
        with self._lock:
            self._mode = None
        if self.endpoint._master is not None or self.endpoint._link is not None:
            self.endpoint.replug_pty(down_s)
        else:
            self.endpoint.drop_client()

    def set_health(self, status: int, code: int = 0, clear_after_resets: int = 1) -> None:
        """A health warning or error; an error stops scanning, and the device refuses to scan
        until ``clear_after_resets`` resets have cleared it (0: until set_health clears it)."""
        with self._lock:
            self.health = P.Health(status, code)
            self._health_resets_left = clear_after_resets
            if status == P.HEALTH_ERROR:
                self._mode = None

    # ------------------------------------------------------------------ requests

    def _on_connect(self) -> None:
        with self._lock:
            self._rx.clear()
            self._mode = None

    def _on_bytes(self, data: bytes) -> None:
        with self._lock:
            self._rx += data
            while self._rx:
                try:
                    parsed = P.parse_request(bytes(self._rx))
                except P.ProtocolError:
                    del self._rx[0]
                    self.counters["bad_request_bytes"] += 1
                    continue
                if parsed is None:
                    break
                cmd, payload, used = parsed
                del self._rx[:used]
                self._handle(cmd, payload)

    def _reply(self, data_type: int, data: bytes) -> None:
        self.endpoint.write(P.descriptor(len(data), P.MODE_SINGLE, data_type) + data)

    def _handle(self, cmd: int, payload: bytes) -> None:
        self.counters[f"cmd_0x{cmd:02x}"] += 1
        if cmd == P.STOP:
            self._mode = None
        elif cmd == P.RESET:
            self._mode = None
            self._pwm = 0
            if self._health_resets_left:
                self._health_resets_left -= 1
                if not self._health_resets_left:
                    self.health = P.Health(P.HEALTH_GOOD, 0)
            threading.Timer(0.003, self.endpoint.write, args=(BANNER,)).start()
        elif cmd == P.GET_INFO:
            self._reply(P.TYPE_INFO, P.encode_info(self.info))
        elif cmd == P.GET_HEALTH:
            self._reply(P.TYPE_HEALTH, P.encode_health(self.health))
        elif cmd == P.GET_SAMPLERATE:
            self._reply(P.TYPE_SAMPLERATE, struct.pack("<HH", round(1e6 / self.p.standard_sps),
                                                       round(1e6 / self.p.express_sps)))
        elif cmd == P.GET_ACC_BOARD_FLAG:
            self._reply(P.TYPE_ACC_BOARD_FLAG, struct.pack("<I", int(self.p.accessory_board)))
        elif cmd == P.SET_MOTOR_PWM and len(payload) == 2:
            pwm = struct.unpack("<H", payload)[0]
            if pwm and not self._pwm:
                self._motor_since = time.monotonic()
            self._pwm = pwm
        elif cmd in (P.SCAN, P.FORCE_SCAN, P.EXPRESS_SCAN):
            if self.health.status == P.HEALTH_ERROR:
                self.counters["scan_refused"] += 1
                return
            express = cmd == P.EXPRESS_SCAN
            self.endpoint.write(P.EXPRESS_DESCRIPTOR if express else P.SCAN_DESCRIPTOR)
            self._start_stream("express" if express else "standard")

    # ------------------------------------------------------------------ streaming

    @property
    def motor_running(self) -> bool:
        if not self.p.accessory_board:
            return True                 # DTR cannot be sensed on a pty or a socket
        return self._pwm > 0 and time.monotonic() - self._motor_since >= self.p.spin_up_s

    def _start_stream(self, mode: str) -> None:
        self._mode = mode
        self._sps = self.p.express_sps if mode == "express" else self.p.standard_sps
        self._deg_per_sample = 360.0 * self.p.rate_hz * (1.0 + self.p.speed_error) / self._sps
        self._theta0 = float(self.rng.uniform(0.0, 360.0))
        self._t0 = None                 # set when the motor is up
        self._sent = 0                  # samples streamed
        self._next_start_q6: int | None = None
        self._rev_angles, self._rev_dists = [], []
        self._first_capsule = True

    def _angles(self, m0: int, m1: int) -> np.ndarray:
        return np.mod(self._theta0 + np.arange(m0, m1) * self._deg_per_sample, 360.0)

    def _times(self, m0: int, m1: int, mono: float, wall: float) -> np.ndarray:
        """The wall time each of samples m0..m1 is taken at: the head turns on its own clock,
        whenever this thread gets to send them."""
        return wall + (self._t0 + np.arange(m0, m1) / self._sps - mono)

    def _measure(self, angles_deg: np.ndarray, t) -> np.ndarray:
        """Millimetres (0 = no return) for device angles (clockwise degrees) at wall times ``t``."""
        r = np.asarray(self.source.ranges(np.radians(-angles_deg), t), float)
        ok = np.isfinite(r) & (r >= self.p.range_min_m) & (r <= self.p.range_max_m)
        return np.where(ok, r * 1000.0, 0.0)

    def _record(self, angles: np.ndarray, dists: np.ndarray, wrap_before: np.ndarray) -> None:
        """Split what was streamed into revolutions as the device defines them (angle wrap)."""
        lo = 0
        for cut in np.flatnonzero(wrap_before):
            self._rev_angles.append(angles[lo:cut])
            self._rev_dists.append(dists[lo:cut])
            self.given.append(GivenRevolution(self._rev_index, np.concatenate(self._rev_angles),
                                              np.concatenate(self._rev_dists)))
            self._rev_index += 1
            self._rev_angles, self._rev_dists = [], []
            lo = cut
        self._rev_angles.append(angles[lo:])
        self._rev_dists.append(dists[lo:])

    def _wraps(self, m0: int, angles: np.ndarray) -> np.ndarray:
        prev = self._angles(m0 - 1, m0) if m0 > 0 else np.array([-1.0])
        return angles < np.concatenate((prev, angles[:-1]))

    def _emit(self, data: bytes) -> None:
        if self._corrupt:
            buf = bytearray(data)
            n = min(self._corrupt, len(buf))
            for i in self.rng.choice(len(buf), size=n, replace=False):
                buf[i] ^= int(self.rng.integers(1, 256))
            self._corrupt -= n
            self.counters["corrupted_bytes"] += n
            data = bytes(buf)
        if self.endpoint.write(data):
            self.counters["stream_bytes"] += len(data)

    def _stream_standard(self, due: int, mono: float, wall: float) -> None:
        m0, m1 = self._sent, due
        if m1 <= m0:
            return
        angles = self._angles(m0, m1)
        dist = self._measure(angles, self._times(m0, m1, mono, wall))
        wraps = self._wraps(m0, angles)
        q6 = np.round(angles * 64.0).astype(np.int64) % P.FULL_CIRCLE_Q6
        q2 = np.round(dist * 4.0).astype(np.int64)
        q2 = np.where(q2 > 0xFFFF, 0, q2)
        quality = np.where(q2 > 0, 47, 0)
        self._record(angles, np.where(q2 > 0, dist, 0.0), wraps)
        self._emit(P.encode_nodes(wraps, quality, q6, q2))
        self._sent = m1

    def _stream_express(self, due: int, mono: float, wall: float) -> None:
        while self._sent + P.CAPSULE_SAMPLES <= due:
            m0 = self._sent
            angles = self._angles(m0, m0 + P.CAPSULE_SAMPLES)
            start_q6 = int(round(angles[0] * 64.0)) % P.FULL_CIRCLE_Q6
            next_q6 = int(round(self._angles(m0 + 32, m0 + 33)[0] * 64.0)) % P.FULL_CIRCLE_Q6
            diff = (next_q6 - start_q6) % P.FULL_CIRCLE_Q6
            nominal = start_q6 / 64.0 + diff / 64.0 * np.arange(32) / 32.0
            residual = np.mod(nominal - angles + 180.0, 360.0) - 180.0
            offset = np.clip(np.round(residual * 8.0), 0, 63).astype(np.int64)
            dist = self._measure(angles, self._times(m0, m0 + P.CAPSULE_SAMPLES, mono, wall))
            mm = np.round(dist).astype(np.int64)
            mm = np.where(mm > 16383, 0, mm)
            self._record(angles, mm.astype(float), self._wraps(m0, angles))
            self._emit(P.encode_capsule(start_q6, self._first_capsule, mm * 4, offset))
            self._first_capsule = False
            self._sent += P.CAPSULE_SAMPLES

    def _run(self) -> None:
        while not self._stop.wait(0.002):
            with self._lock:
                if self._mode is None or not self.motor_running:
                    continue
                now = time.monotonic()
                if self._t0 is None:
                    self._t0 = now
                due = int((now - self._t0) * self._sps)
                if due - self._sent > 0.05 * self._sps:
                    # the emulator was starved (a busy host): a real head does not send the
                    # missed samples in a burst, it simply is where it is now
                    self.counters["stream_stalls"] += 1
                    self._t0 = now - self._sent / self._sps
                    due = self._sent + 1
                wall = time.time()
                if self._mode == "standard":
                    self._stream_standard(due, now, wall)
                else:
                    self._stream_express(due, now, wall)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sim.devices.rplidar", description=__doc__.split("\n\n")[0])
    where = ap.add_mutually_exclusive_group(required=True)
    where.add_argument("--tcp", metavar="127.0.0.1:PORT", help="serve on a loopback TCP port")
    where.add_argument("--pty", metavar="PATH", help="serve on a pty, symlinked at PATH")
    ap.add_argument("--rate", type=float, default=10.0, help="revolutions per second")
    ap.add_argument("--no-accessory-board", action="store_true", help="an A1-style motor on DTR")
    args = ap.parse_args(argv)
    logs.setup("sim-rplidar")
    emu = RplidarEmulator(params=EmulatorParams(rate_hz=args.rate, accessory_board=not args.no_accessory_board))
    try:
        url = emu.serve_tcp(*parse_tcp(args.tcp)) if args.tcp else emu.serve_pty(args.pty)
    except (OSError, ValueError) as exc:
        log.error("cannot serve the RPLIDAR emulator: %s", exc)
        return 2
    log.info("RPLIDAR A2 emulator on %s (a fixed room); the lidar service: LIDAR_PORT=%s", url, url)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    stop.wait()
    emu.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
