"""The simulated chassis: the firmware's own core (software in the loop) on a wheel/motor model,
presented to the base bridge as an SLCAN adapter on a loopback TCP port or a pty.

Runs alone (``python -m sim.devices.chassis --tcp 127.0.0.1:PORT``) or inside the sim service,
which reads the body velocity to move the robot in the world. The core ticks at 1 kHz of
simulated time, kept on the wall clock by a catch-up loop."""

from __future__ import annotations

import argparse
import collections
import itertools
import logging
import math
import queue
import signal
import sys
import threading
import time

import numpy as np

from dompi import logs

from .firmware_core import FirmwareCore, Inputs, Outputs
from .serial_endpoint import parse_tcp
from .slcan_adapter import SlcanAdapter
from .wheel_model import WheelModel, WheelModelParams

MOTION_COMMAND_ID = 0x111
log = logging.getLogger("sim.chassis")


class SimulatedChassis:
    def __init__(self, wheel_params: WheelModelParams | None = None, seed: int = 0,
                 command_log: int = 10_000):
        self.core = FirmwareCore()
        self.wheels = WheelModel(self.core.params, wheel_params, seed)
        self.adapter = SlcanAdapter(self._on_frame)
        self._rx: queue.SimpleQueue[tuple[int, bytes]] = queue.SimpleQueue()
        self._in, self._out = Inputs(), Outputs()
        self._lock = threading.Lock()     # guards the core, the wheels and the logs
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.silenced_until = 0.0         # fault injection: feedback frames dropped until then
        self.late_ticks = 0               # ticks skipped because the loop fell > 50 ms behind
        # (wall time, v, w) of every motion command frame received, for tests and the sim
        self.commands: collections.deque = collections.deque(maxlen=command_log)
        # (wall time, mean |wheel speed| rad/s), every 10 ms
        self.wheel_trace: collections.deque = collections.deque(maxlen=command_log)
        # The body's pose from where the chassis started (x, y, unwrapped θ), moved by the wheels
        # each tick, and its last second: the world's robot is where the wheels put it, and the
        # lidar emulator looks from where the body was when each beam was taken, however late
        # the threads ran (a busy host).
        self._pose = (0.0, 0.0, 0.0)
        self.pose_trace: collections.deque = collections.deque(maxlen=1000)   # (time, x, y, θ)
        self._wall0: float | None = None  # the wall time of tick 0 once it runs on the clock
        self._skipped_ms = 0

    # ------------------------------------------------------------------ endpoints

    def serve_tcp(self, host: str = "127.0.0.1", port: int = 0) -> str:
        return self.adapter.endpoint.serve_tcp(host, port)

    def serve_pty(self, link: str) -> str:
        return self.adapter.endpoint.serve_pty(link)

    def _on_frame(self, can_id: int, data: bytes) -> None:
        self._rx.put((can_id, data))      # the adapter's thread never touches the core

    # ------------------------------------------------------------------ stepping

    def step(self, ticks: int = 1) -> None:
        """Advance the core and the wheels by ``ticks`` milliseconds (lockstep or real time)."""
        with self._lock:
            for _ in range(ticks):
                while True:
                    try:
                        can_id, data = self._rx.get_nowait()
                    except queue.Empty:
                        break
                    if can_id == MOTION_COMMAND_ID and len(data) == 8:
                        v = int.from_bytes(data[0:2], "big", signed=True) / 1000.0
                        w = int.from_bytes(data[2:4], "big", signed=True) / 1000.0
                        self.commands.append((time.time(), v, w))
                    self.core.on_frame(can_id, data)
                self.wheels.fill_inputs(self._in)
                self.core.tick(self._in, self._out)
                self.wheels.step(self._out, 0.001)
                self._move_body(0.001)
                silent = time.monotonic() < self.silenced_until
                while (frame := self.core.pop_tx()) is not None:
                    if not silent:
                        self.adapter.send_frame(*frame)
                if self.core.now_ms % 10 == 0:
                    self.wheel_trace.append((time.time(), self.wheel_speed()))

    def _tick_time(self) -> float:
        """When this tick is, on the wall clock once running (tick n is due n ms after the start,
        skipped ticks included), else on the core's own clock."""
        ms = self.core.now_ms + self._skipped_ms
        return ms / 1000.0 if self._wall0 is None else self._wall0 + ms / 1000.0

    def _move_body(self, dt: float) -> None:
        v, w = self.wheels.body_velocity()
        x, y, th = self._pose
        heading = th + 0.5 * w * dt
        self._pose = (x + v * math.cos(heading) * dt, y + v * math.sin(heading) * dt, th + w * dt)
        self.pose_trace.append((self._tick_time(), *self._pose))

    def body_pose(self) -> tuple[float, float, float]:
        """Where the wheels have put the body, from the chassis' start (θ unwrapped)."""
        with self._lock:
            return self._pose

    def body_pose_at(self, times) -> np.ndarray:
        """N×3 poses (from the chassis' start, θ unwrapped) at wall ``times``: interpolated in
        the last second's trace; past its end, moved on at the body's velocity."""
        times = np.atleast_1d(np.asarray(times, float))
        with self._lock:
            trace = None
            if self.pose_trace and len(times):
                # the ticks since the earliest time asked (1 ms apart), not the whole second
                span = self.pose_trace[-1][0] - float(times.min())
                k = min(len(self.pose_trace), max(2, int(span * 1000.0) + 3))
                trace = np.array(list(itertools.islice(reversed(self.pose_trace), k))[::-1], float)
            v, w = self.wheels.body_velocity()
            pose = self._pose
        if trace is None:
            return np.tile(pose, (len(times), 1))
        out = np.column_stack([np.interp(times, trace[:, 0], trace[:, k]) for k in (1, 2, 3)])
        ahead = np.clip(times - trace[-1, 0], 0.0, 0.05)          # a tick or a few not yet run
        if ahead.any():
            th = out[:, 2] + 0.5 * w * ahead
            out[:, 0] += v * np.cos(th) * ahead
            out[:, 1] += v * np.sin(th) * ahead
            out[:, 2] += w * ahead
        return out

    def wheel_speed(self) -> float:
        return sum(abs(s) for s in self.wheels.speed) / 4.0

    def body_velocity(self) -> tuple[float, float]:
        with self._lock:
            return self.wheels.body_velocity()

    def status(self) -> dict:
        with self._lock:
            s = self.core.status().as_dict()
        s.update(adapter=dict(self.adapter.counters), late_ticks=self.late_ticks,
                 connections=self.adapter.endpoint.connections)
        return s

    # ------------------------------------------------------------------ real time

    def start(self) -> "SimulatedChassis":
        self._thread = threading.Thread(target=self._run, name="sim-chassis", daemon=True)
        self._thread.start()
        return self

    def _run(self) -> None:
        t0 = time.monotonic()
        with self._lock:
            self._wall0 = time.time() - self.core.now_ms / 1000.0
        done = 0
        while not self._stop.is_set():
            due = int((time.monotonic() - t0) * 1000.0) - done
            if due > 50:                  # the process was starved: skip, do not race to catch up
                self.late_ticks += due - 1
                done += due - 1
                with self._lock:
                    self._skipped_ms += due - 1
                due = 1
            if due > 0:
                self.step(due)
                done += due
            self._stop.wait(0.001)

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
        self.adapter.endpoint.close()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sim.devices.chassis", description=__doc__.split("\n\n")[0])
    where = ap.add_mutually_exclusive_group(required=True)
    where.add_argument("--tcp", metavar="127.0.0.1:PORT", help="serve SLCAN on a loopback TCP port")
    where.add_argument("--pty", metavar="PATH", help="serve SLCAN on a pty, symlinked at PATH")
    ap.add_argument("--status-every", type=float, default=0.0, metavar="SEC",
                    help="log the core's status this often (0: never)")
    args = ap.parse_args(argv)
    logs.setup("sim-chassis")
    chassis = SimulatedChassis()
    try:
        url = chassis.serve_tcp(*parse_tcp(args.tcp)) if args.tcp else chassis.serve_pty(args.pty)
    except (OSError, ValueError) as exc:
        log.error("cannot serve the simulated chassis: %s", exc)
        return 2
    chassis.start()
    log.info("simulated chassis on %s (python-can: interface=slcan channel=%s)", url, url)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    next_status = time.monotonic() + args.status_every
    while not stop.wait(0.1):
        if args.status_every and time.monotonic() >= next_status:
            s = chassis.status()
            log.info("mode %d faults 0x%02x motors %s v %.2f w %.2f rx %d malformed %d",
                     s["control_mode"], s["faults"], "on" if s["motors_enabled"] else "off",
                     s["measured_v_mps"], s["measured_w_rad_s"], s["rx_frames"], s["rx_malformed"])
            next_status += args.status_every
    chassis.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
