"""The device side of an SLCAN (LAWICEL ASCII) USB-CAN adapter, as python-can's ``slcan``
interface talks to it: ``S6``/``O``/``C`` configure and open the channel, ``tIIILDD…`` carries a
standard frame each way, ``\\r`` acknowledges and ``\\a`` refuses. The bus behind it is the
simulated chassis."""

from __future__ import annotations

import logging
import threading
from typing import Callable

from .serial_endpoint import SerialEndpoint

log = logging.getLogger("sim.devices.slcan")

OK, ERROR = b"\r", b"\a"
BITRATES = {"S0": 10_000, "S1": 20_000, "S2": 50_000, "S3": 100_000, "S4": 125_000,
            "S5": 250_000, "S6": 500_000, "S7": 800_000, "S8": 1_000_000}
MAX_LINE = 64


def parse_frame(line: str) -> tuple[int, bytes]:
    """``tIIIL<data>`` → (id, data); ValueError names what is wrong."""
    if len(line) < 5:
        raise ValueError(f"frame too short: {line!r}")
    can_id = int(line[1:4], 16)
    length = int(line[4])
    if length > 8:
        raise ValueError(f"DLC {length} > 8")
    hexdata = line[5:]
    if len(hexdata) != 2 * length:
        raise ValueError(f"DLC {length} but {len(hexdata)} hex digits")
    return can_id, bytes.fromhex(hexdata)


def format_frame(can_id: int, data: bytes) -> bytes:
    return f"t{can_id:03X}{len(data):d}{data.hex().upper()}\r".encode()


class SlcanAdapter:
    def __init__(self, on_frame: Callable[[int, bytes], None], bus_bitrate: int = 500_000):
        self.on_frame = on_frame
        self.bus_bitrate = bus_bitrate
        self.bitrate = 0
        self.is_open = False
        self.counters = {"rx_frames": 0, "tx_frames": 0, "bad_lines": 0, "tx_dropped": 0}
        self._buf = bytearray()
        self._lock = threading.Lock()
        self.endpoint = SerialEndpoint(self._on_bytes, self._on_connect, name="slcan")

    def _on_connect(self) -> None:
        with self._lock:
            self._buf.clear()
            self.is_open = False

    def _on_bytes(self, data: bytes) -> None:
        replies = bytearray()
        with self._lock:
            self._buf.extend(data)
            while True:
                end = self._buf.find(b"\r")
                if end < 0:
                    if len(self._buf) > MAX_LINE:   # garbage without a terminator
                        self._buf.clear()
                        self.counters["bad_lines"] += 1
                    break
                raw = bytes(self._buf[:end])
                del self._buf[: end + 1]
                replies += self._command(raw)
        if replies:
            self.endpoint.write(bytes(replies))

    def _command(self, raw: bytes) -> bytes:
        try:
            line = raw.decode("ascii").strip("\n")
        except UnicodeDecodeError:
            self.counters["bad_lines"] += 1
            return ERROR
        if not line:
            return OK
        cmd = line[0]
        if line in BITRATES:
            self.bitrate = BITRATES[line]
            return OK
        if cmd in "OL":
            self.is_open = True
            return OK
        if cmd == "C":
            self.is_open = False
            return OK
        if cmd == "V":
            return b"V1013\r"
        if cmd == "N":
            return b"NSIM0\r"
        if cmd == "F":
            return b"F00\r"
        if cmd in "tT rR":
            if not self.is_open:
                self.counters["bad_lines"] += 1
                return ERROR
            if cmd != "t":                     # extended or remote: nothing on this bus uses them
                return b"z\r"
            try:
                can_id, data = parse_frame(line)
            except ValueError as exc:
                self.counters["bad_lines"] += 1
                log.debug("bad frame line: %s", exc)
                return ERROR
            if self.bitrate and self.bitrate != self.bus_bitrate:
                self.counters["bad_lines"] += 1    # a wrong bitrate never reaches the node
                return ERROR
            self.counters["rx_frames"] += 1
            self.on_frame(can_id, data)
            return b"z\r"
        self.counters["bad_lines"] += 1
        return ERROR

    def send_frame(self, can_id: int, data: bytes) -> None:
        if not self.is_open:
            return
        if self.endpoint.write(format_frame(can_id, data)):
            self.counters["tx_frames"] += 1
        else:
            self.counters["tx_dropped"] += 1
