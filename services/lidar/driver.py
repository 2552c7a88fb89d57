"""The RPLIDAR A2 over pyserial: requests, descriptors and the scan stream on one port.

Any pyserial URL works (``/dev/ttyUSB0``, a pty path, ``socket://127.0.0.1:PORT``). Every read
has a deadline; a descriptor is hunted for (leftover scan bytes after an unclean stop are skipped
and counted, not an error); errors are ``LidarError`` with one readable sentence."""

from __future__ import annotations

import errno
import struct
import time

import serial

from dompi import rplidar as P


def _why(exc: Exception) -> str:
    """pyserial's reason, in a few words where it is a common one (it repeats the path twice)."""
    code = getattr(exc, "errno", None)
    text = str(exc)
    if code == errno.ENOENT or "No such file or directory" in text:
        return "no such device (is the lidar plugged in, and the path right?)"
    if code == errno.EACCES or "Permission denied" in text:
        return "permission denied (the user needs the serial port's group, e.g. dialout)"
    return text


class LidarError(Exception):
    """The device did not answer as the protocol says; the message says what and where."""


class RplidarDriver:
    def __init__(self, url: str, baudrate: int = 115200, timeout_s: float = 1.0, motor_pwm: int = P.DEFAULT_MOTOR_PWM):
        self.url = url
        self.baudrate = baudrate
        self.timeout_s = timeout_s
        self.motor_pwm = motor_pwm
        self.port: serial.SerialBase | None = None
        self.skipped_bytes = 0          # junk before a descriptor
        self.accessory_board = True

    # ------------------------------------------------------------------ port

    def open(self) -> None:
        try:
            self.port = serial.serial_for_url(self.url, baudrate=self.baudrate, timeout=0.02,
                                              write_timeout=self.timeout_s)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise LidarError(f"cannot open {self.url}: {_why(exc)}") from None

    def close(self) -> None:
        port, self.port = self.port, None
        if port is not None:
            try:
                port.close()
            except (serial.SerialException, OSError):
                pass

    def _port(self) -> serial.SerialBase:
        if self.port is None:
            raise LidarError(f"{self.url} is not open")
        return self.port

    def send(self, raw: bytes) -> None:
        try:
            self._port().write(raw)
            self._port().flush()
        except (serial.SerialException, OSError) as exc:
            raise LidarError(f"write to {self.url} failed: {exc}") from None

    def read_available(self, min_bytes: int = 1) -> bytes:
        """Whatever has arrived, at least ``min_bytes`` unless the port timeout passes first:
        one capsule per read in express mode instead of a wake-up per byte."""
        port = self._port()
        try:
            return port.read(max(min_bytes, port.in_waiting))
        except (serial.SerialException, OSError) as exc:
            raise LidarError(f"read from {self.url} failed: {exc}") from None

    def _read_exact(self, n: int, deadline: float, what: str) -> bytes:
        buf = bytearray()
        port = self._port()
        while len(buf) < n:
            if time.monotonic() > deadline:
                raise LidarError(f"{what}: timed out with {len(buf)} of {n} bytes from {self.url}")
            try:
                buf += port.read(n - len(buf))
            except (serial.SerialException, OSError) as exc:
                raise LidarError(f"read from {self.url} failed: {exc}") from None
        return bytes(buf)

    def flush_input(self, quiet_s: float = 0.02) -> int:
        """Discard everything until the line has been quiet for ``quiet_s``; returns the count."""
        dropped = 0
        port = self._port()
        end = time.monotonic() + 0.5
        quiet_until = time.monotonic() + quiet_s
        while time.monotonic() < end:
            try:
                chunk = port.read(max(1, port.in_waiting))
            except (serial.SerialException, OSError) as exc:
                raise LidarError(f"read from {self.url} failed: {exc}") from None
            if chunk:
                dropped += len(chunk)
                quiet_until = time.monotonic() + quiet_s
            elif time.monotonic() >= quiet_until:
                break
        return dropped

    # ------------------------------------------------------------------ requests

    def read_descriptor(self, what: str) -> P.Descriptor:
        deadline = time.monotonic() + self.timeout_s
        prev = -1
        while True:
            b = self._read_exact(1, deadline, f"{what} descriptor")[0]
            if prev == P.SYNC and b == P.SYNC2:
                return P.parse_descriptor(bytes((P.SYNC, P.SYNC2)) + self._read_exact(5, deadline, f"{what} descriptor"))
            if prev != -1:
                self.skipped_bytes += 1
            prev = b

    def query(self, cmd: int, payload: bytes, data_type: int, length: int, what: str) -> bytes:
        self.send(P.request(cmd, payload))
        d = self.read_descriptor(what)
        if d.data_type != data_type or d.length != length or d.mode != P.MODE_SINGLE:
            raise LidarError(f"{what}: descriptor type 0x{d.data_type:02x} length {d.length}, "
                             f"expected type 0x{data_type:02x} length {length}")
        return self._read_exact(length, time.monotonic() + self.timeout_s, what)

    def stop(self) -> None:
        """Stop any scan and drop what it left in the pipe (the SDK's 'incorrect descriptor')."""
        self.send(P.request(P.STOP))
        time.sleep(0.002)
        self.skipped_bytes += self.flush_input()

    def reset(self) -> None:
        """Reboot the core; it prints a banner, which is discarded."""
        self.send(P.request(P.RESET))
        time.sleep(0.01)                 # the protocol asks for at least 2 ms
        self.skipped_bytes += self.flush_input(0.05)

    def info(self) -> P.DeviceInfo:
        return P.parse_info(self.query(P.GET_INFO, b"", P.TYPE_INFO, 20, "GET_INFO"))

    def health(self) -> P.Health:
        return P.parse_health(self.query(P.GET_HEALTH, b"", P.TYPE_HEALTH, 3, "GET_HEALTH"))

    def detect_accessory_board(self) -> bool:
        """A2/A3 answer GET_ACC_BOARD_FLAG and take the motor PWM; A1 ignores it (DTR motor)."""
        try:
            data = self.query(P.GET_ACC_BOARD_FLAG, bytes(4), P.TYPE_ACC_BOARD_FLAG, 4, "GET_ACC_BOARD_FLAG")
            self.accessory_board = bool(struct.unpack("<I", data)[0] & 1)
        except LidarError:
            self.accessory_board = False
            self.flush_input()
        return self.accessory_board

    def motor(self, on: bool) -> None:
        if self.accessory_board:
            self.send(P.motor_pwm_request(self.motor_pwm if on else 0))
        else:
            try:
                self._port().dtr = not on    # DTR high stops the motor
            except (serial.SerialException, OSError, ValueError) as exc:
                raise LidarError(f"cannot set DTR on {self.url}: {exc}") from None

    def start_scan(self, express: bool) -> None:
        if express:
            self.send(P.express_scan_request())
            d = self.read_descriptor("EXPRESS_SCAN")
            ok = (d.length, d.mode, d.data_type) == (P.CAPSULE_BYTES, P.MODE_MULTI, P.TYPE_CAPSULED)
        else:
            self.send(P.request(P.SCAN))
            d = self.read_descriptor("SCAN")
            ok = (d.length, d.mode, d.data_type) == (P.NODE_BYTES, P.MODE_MULTI, P.TYPE_MEASUREMENT)
        if not ok:
            raise LidarError(f"{'EXPRESS_SCAN' if express else 'SCAN'}: unexpected descriptor {d}")

    def shutdown(self) -> None:
        """Stop the scan and the motor, close the port; quiet about a port already gone."""
        if self.port is None:
            return
        try:
            self.send(P.request(P.STOP))
            self.motor(False)
        except LidarError:
            pass
        self.close()
