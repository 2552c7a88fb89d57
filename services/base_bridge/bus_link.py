"""The python-can bus as a resilient link: opened with retries (one readable line per cause,
not a traceback), read on its own thread into a queue, reopened after an I/O failure or bus-off.

The interface and channel come from the config, overridden by ``CAN_INTERFACE`` and
``CAN_CHANNEL`` as python-can users expect: ``socketcan``/``can0`` on the robot, ``slcan`` over a
pty or ``socket://127.0.0.1:PORT`` against the simulated base."""

from __future__ import annotations

import os
import queue
import threading
import time
from typing import Callable

import can
import serial

from dompi.devices import check_can_interface, check_serial_url
from dompi.logs import DeviceWait, Throttle

TX_TIMEOUTS_TO_WARN = 3      # send timeouts in a row: the adapter stopped reading, not a busy host

from .params import CanParams


def bus_settings(p: CanParams, env=os.environ) -> dict:
    """python-can's keyword arguments; an interface it does not know, or an slcan channel with a
    URL scheme pyserial does not know, is refused here (UserError), never retried."""
    interface = env.get("CAN_INTERFACE") or p.interface
    channel = env.get("CAN_CHANNEL") or p.channel
    source = "CAN_INTERFACE" if env.get("CAN_INTERFACE") else "base_bridge.can.interface"
    check_can_interface(interface, source)
    if interface == "slcan":
        check_serial_url(channel, "CAN_CHANNEL" if env.get("CAN_CHANNEL") else "base_bridge.can.channel")
    kwargs = {"interface": interface, "channel": channel, "bitrate": int(env.get("CAN_BITRATE") or p.bitrate)}
    if interface == "slcan":
        kwargs["sleep_after_open"] = p.slcan_sleep_after_open_s
    return kwargs


class BusLink:
    def __init__(self, p: CanParams, log, on_open: Callable[[], None], throttle_s: float = 5.0,
                 on_frame: Callable[[], None] = lambda: None):
        self.p = p
        self.settings = bus_settings(p)
        self.log = log
        self._throttle = Throttle(log, throttle_s)
        self._device = DeviceWait(log, self._throttle, "open")
        self._on_open = on_open
        self._on_frame = on_frame          # a frame is queued (the service wakes its node)
        self.frames: queue.SimpleQueue[tuple[can.Message, float]] = queue.SimpleQueue()
        self._bus: can.BusABC | None = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._reopen = threading.Event()
        self._thread = threading.Thread(target=self._run, name="can-link", daemon=True)
        self.opens = 0
        self.open_failures = 0
        self.tx_errors = 0
        self.tx_timeouts_in_row = 0
        self.rx_errors = 0

    @property
    def describe(self) -> str:
        return f"{self.settings['interface']} {self.settings['channel']}"

    @property
    def is_open(self) -> bool:
        return self._bus is not None

    def start(self) -> None:
        self._thread.start()

    def request_reopen(self) -> None:
        self._reopen.set()

    def send(self, msg: can.Message) -> bool:
        with self._lock:
            bus = self._bus
        if bus is None:
            return False
        try:
            bus.send(msg, timeout=0.01)
            self.tx_timeouts_in_row = 0
            return True
        except can.CanError as exc:
            self.tx_errors += 1
            if isinstance(exc.__cause__, serial.SerialTimeoutException):
                # a write that outran its 10 ms (pyserial also says so when the bytes went out
                # but the thread was descheduled past the deadline): this frame is lost, the link
                # is not, and the next command follows within a period; a reopen would stop the
                # wheels for the firmware's command timeout. One now and then is a busy host
                # (said at info, counted); several in a row is an adapter that stopped reading.
                self.tx_timeouts_in_row += 1
                line = (f"CAN send timed out on {self.describe}: frame dropped "
                        f"({self.tx_errors} send errors so far)")
                if self.tx_timeouts_in_row >= TX_TIMEOUTS_TO_WARN:
                    self._throttle.warning("tx-timeout", line + f", {self.tx_timeouts_in_row} in a row")
                else:
                    self._throttle.info("tx-timeout-once", line)
                return False
            self._throttle.warning("tx", f"CAN send failed on {self.describe}: {exc}")
            self._reopen.set()
            return False

    def _open(self) -> bool:
        try:
            bus = can.Bus(**self.settings)
        except (can.CanError, OSError, ValueError) as exc:
            self.open_failures += 1
            every = f"retrying every {self.p.reopen_s:g} s"
            self._device.failed(f"waiting for the CAN bus {self.describe} ({exc}); {every}",
                                f"CAN bus {self.describe} unavailable: {exc}; {every}")
            return False
        with self._lock:
            self._bus = bus
        self.opens += 1
        self._device.opened()
        self.log.info("CAN bus %s open", self.describe)
        self._on_open()
        return True

    def _close(self) -> None:
        with self._lock:
            bus, self._bus = self._bus, None
        if bus is not None:
            try:
                bus.shutdown()
            except (can.CanError, OSError) as exc:
                self.log.debug("CAN shutdown: %s", exc)

    def _run(self) -> None:
        while not self._stop.is_set():
            if self._bus is None:
                if not self._open():
                    self._stop.wait(self.p.reopen_s)
                continue
            if self._reopen.is_set():
                self._reopen.clear()
                self.log.warning("reopening CAN bus %s", self.describe)
                self._close()
                continue
            try:
                msg = self._bus.recv(timeout=0.02)
            except (can.CanError, OSError) as exc:
                self.rx_errors += 1
                self._throttle.warning("rx", f"CAN bus {self.describe} failed: {exc}; reopening")
                self._close()
                self._stop.wait(min(self.p.reopen_s, 0.2))
                continue
            if msg is not None:
                self.frames.put((msg, time.monotonic()))
                self._on_frame()

    def stop(self, last_frames: list[can.Message] = ()) -> None:
        """Send the parting frames (zero velocity, standby), then close the port."""
        for msg in last_frames:
            self.send(msg)
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=1.0)
        self._close()
