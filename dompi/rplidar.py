"""The RPLIDAR A1/A2 serial protocol as pure functions over bytes (no I/O), for the driver and
for the device emulator. Byte layouts are Slamtec's (rplidar_sdk sl_lidar_cmd.h / protocol.h);
the code is ours.

Requests: ``A5 cmd`` or ``A5 cmd len payload checksum`` (XOR of every byte before it).
Responses: a 7-byte descriptor ``A5 5A`` + 30-bit length | 2-bit mode + data type, then data.
Angles travel clockwise in q6 (degrees × 64), distances in q2 (millimetres × 4)."""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

SYNC = 0xA5
SYNC2 = 0x5A

STOP = 0x25
RESET = 0x40
SCAN = 0x20
FORCE_SCAN = 0x21
EXPRESS_SCAN = 0x82
GET_INFO = 0x50
GET_HEALTH = 0x52
GET_SAMPLERATE = 0x59
SET_MOTOR_PWM = 0xF0
GET_ACC_BOARD_FLAG = 0xFF

TYPE_MEASUREMENT = 0x81
TYPE_CAPSULED = 0x82
TYPE_INFO = 0x04
TYPE_HEALTH = 0x06
TYPE_SAMPLERATE = 0x15
TYPE_ACC_BOARD_FLAG = 0xFF

MODE_SINGLE = 0
MODE_MULTI = 1

HEALTH_GOOD, HEALTH_WARNING, HEALTH_ERROR = 0, 1, 2
HEALTH_NAMES = {0: "good", 1: "warning", 2: "error"}

NODE_BYTES = 5
CAPSULE_BYTES = 84
CABINS = 16
CAPSULE_SAMPLES = 32
DEFAULT_MOTOR_PWM = 660            # Slamtec's default for the A2
EXPRESS_MIN_FIRMWARE = (1, 17)     # express scan needs firmware 1.17 or newer
FULL_CIRCLE_Q6 = 360 << 6


class ProtocolError(ValueError):
    """Bytes that are not what the protocol allows at this point."""


# ---------------------------------------------------------------------- requests


def request(cmd: int, payload: bytes = b"") -> bytes:
    if not payload:
        return bytes((SYNC, cmd))
    if len(payload) > 255:
        raise ValueError("payload longer than 255 bytes")
    body = bytes((SYNC, cmd, len(payload))) + payload
    checksum = 0
    for b in body:
        checksum ^= b
    return body + bytes((checksum,))


def motor_pwm_request(pwm: int) -> bytes:
    if not 0 <= pwm <= 1023:
        raise ValueError(f"motor PWM {pwm} outside 0..1023")
    return request(SET_MOTOR_PWM, struct.pack("<H", pwm))


def express_scan_request() -> bytes:
    """Legacy express (capsuled) mode: working mode 0, no flags."""
    return request(EXPRESS_SCAN, bytes(5))


def parse_request(buf: bytes) -> tuple[int, bytes, int] | None:
    """(cmd, payload, bytes used) from the front of ``buf``; None if incomplete; raises
    ProtocolError on a bad sync byte or checksum (emulator side)."""
    if not buf:
        return None
    if buf[0] != SYNC:
        raise ProtocolError(f"request starts with 0x{buf[0]:02x}, not 0xA5")
    if len(buf) < 2:
        return None
    cmd = buf[1]
    if cmd < 0x80:                    # commands below 0x80 carry no payload
        return cmd, b"", 2
    if len(buf) < 3:
        return None
    n = buf[2]
    if len(buf) < 4 + n:
        return None
    checksum = 0
    for b in buf[: 3 + n]:
        checksum ^= b
    if checksum != buf[3 + n]:
        raise ProtocolError(f"request 0x{cmd:02x}: checksum 0x{buf[3 + n]:02x}, expected 0x{checksum:02x}")
    return cmd, bytes(buf[3: 3 + n]), 4 + n


# ---------------------------------------------------------------------- descriptors


@dataclass(frozen=True)
class Descriptor:
    length: int
    mode: int
    data_type: int


def descriptor(length: int, mode: int, data_type: int) -> bytes:
    return bytes((SYNC, SYNC2)) + struct.pack("<I", (length & 0x3FFFFFFF) | (mode << 30)) + bytes((data_type,))


def parse_descriptor(b: bytes) -> Descriptor:
    if len(b) != 7 or b[0] != SYNC or b[1] != SYNC2:
        raise ProtocolError(f"bad response descriptor {bytes(b).hex()}")
    word = struct.unpack("<I", b[2:6])[0]
    return Descriptor(word & 0x3FFFFFFF, word >> 30, b[6])


SCAN_DESCRIPTOR = descriptor(NODE_BYTES, MODE_MULTI, TYPE_MEASUREMENT)
EXPRESS_DESCRIPTOR = descriptor(CAPSULE_BYTES, MODE_MULTI, TYPE_CAPSULED)


# ---------------------------------------------------------------------- info and health


@dataclass(frozen=True)
class DeviceInfo:
    model: int
    firmware: tuple[int, int]     # (major, minor)
    hardware: int
    serial: str

    @property
    def supports_express(self) -> bool:
        return self.firmware >= EXPRESS_MIN_FIRMWARE


def encode_info(info: DeviceInfo) -> bytes:
    serial = bytes.fromhex(info.serial)
    if len(serial) != 16:
        raise ValueError("serial number is 16 bytes")
    return bytes((info.model, info.firmware[1], info.firmware[0], info.hardware)) + serial


def parse_info(b: bytes) -> DeviceInfo:
    if len(b) != 20:
        raise ProtocolError(f"device info is 20 bytes, got {len(b)}")
    return DeviceInfo(b[0], (b[2], b[1]), b[3], bytes(b[4:20]).hex().upper())


@dataclass(frozen=True)
class Health:
    status: int
    error_code: int

    @property
    def name(self) -> str:
        return HEALTH_NAMES.get(self.status, f"unknown({self.status})")


def encode_health(h: Health) -> bytes:
    return struct.pack("<BH", h.status, h.error_code)


def parse_health(b: bytes) -> Health:
    if len(b) != 3:
        raise ProtocolError(f"health is 3 bytes, got {len(b)}")
    status, code = struct.unpack("<BH", b)
    if status > 2:
        raise ProtocolError(f"health status {status} is not 0, 1 or 2")
    return Health(status, code)


# ---------------------------------------------------------------------- standard scan nodes


def encode_nodes(start: np.ndarray, quality: np.ndarray, angle_q6: np.ndarray, dist_q2: np.ndarray) -> bytes:
    """5-byte measurement nodes: quality(6) | ¬S | S; angle_q6 << 1 | C=1 (LE); dist_q2 (LE)."""
    n = len(angle_q6)
    out = np.empty((n, NODE_BYTES), np.uint8)
    s = start.astype(np.uint8) & 1
    out[:, 0] = ((quality.astype(np.uint16) & 0x3F) << 2).astype(np.uint8) | ((s ^ 1) << 1) | s
    a = (angle_q6.astype(np.uint32) & 0x7FFF) << 1 | 1
    out[:, 1] = a & 0xFF
    out[:, 2] = a >> 8
    d = dist_q2.astype(np.uint32) & 0xFFFF
    out[:, 3] = d & 0xFF
    out[:, 4] = d >> 8
    return out.tobytes()


def node_valid(b0: np.ndarray, b1: np.ndarray) -> np.ndarray:
    """The two per-node checks: S and ¬S differ, and the check bit is 1."""
    return (((b0 ^ (b0 >> 1)) & 1) == 1) & ((b1 & 1) == 1)


def decode_nodes(raw: np.ndarray):
    """(start, quality, angle_q6, dist_q2, valid) for an N×5 uint8 array of nodes."""
    b0, b1 = raw[:, 0], raw[:, 1]
    start = (b0 & 1).astype(bool)
    quality = b0 >> 2
    angle_q6 = (b1.astype(np.uint16) >> 1) | (raw[:, 2].astype(np.uint16) << 7)
    dist_q2 = raw[:, 3].astype(np.uint16) | (raw[:, 4].astype(np.uint16) << 8)
    valid = node_valid(b0, b1) & (angle_q6 < FULL_CIRCLE_Q6)
    return start, quality, angle_q6, dist_q2, valid


# ---------------------------------------------------------------------- express capsules


@dataclass(frozen=True)
class Capsule:
    start_angle_q6: int
    new_scan: bool            # the first capsule after the scan started: no predecessor
    dist_q2: np.ndarray       # 32 distances, q2 with the low two bits cleared (1 mm steps)
    offset_q3: np.ndarray     # 32 angle offsets, q3 (1/8 °), 0..63


def capsule_checksum(body: bytes | np.ndarray) -> int:
    return int(np.bitwise_xor.reduce(np.frombuffer(bytes(body), np.uint8))) if len(body) else 0


def encode_capsule(start_angle_q6: int, new_scan: bool, dist_q2: np.ndarray, offset_q3: np.ndarray) -> bytes:
    """An 84-byte capsule; ``dist_q2`` loses its low two bits (they carry offset bits)."""
    d = np.asarray(dist_q2, np.uint32) & 0xFFFC
    off = np.asarray(offset_q3, np.uint32) & 0x3F
    da = (d | (off >> 4)).astype(np.uint16)           # high two offset bits in the distance word
    lo = (off & 0xF).astype(np.uint8)
    cabins = np.empty((CABINS, 5), np.uint8)
    cabins[:, 0] = da[0::2] & 0xFF
    cabins[:, 1] = da[0::2] >> 8
    cabins[:, 2] = da[1::2] & 0xFF
    cabins[:, 3] = da[1::2] >> 8
    cabins[:, 4] = lo[0::2] | (lo[1::2] << 4)
    body = struct.pack("<H", (start_angle_q6 & 0x7FFF) | (0x8000 if new_scan else 0)) + cabins.tobytes()
    cs = capsule_checksum(body)
    return bytes((0xA0 | (cs & 0xF), 0x50 | (cs >> 4))) + body


def capsule_sync_ok(b0: int, b1: int) -> bool:
    return (b0 >> 4) == 0xA and (b1 >> 4) == 0x5


def decode_capsules(raw: np.ndarray):
    """Vectorised over an N×84 uint8 array: (ok, start_q6, new_scan, dist_q2 N×32, offset_q3
    N×32), ``ok`` false where the sync nibbles or the checksum are wrong."""
    sync = ((raw[:, 0] >> 4) == 0xA) & ((raw[:, 1] >> 4) == 0x5)
    cs = (raw[:, 0] & 0xF) | ((raw[:, 1] & 0xF) << 4)
    ok = sync & (np.bitwise_xor.reduce(raw[:, 2:], axis=1) == cs)
    word = raw[:, 2].astype(np.uint16) | (raw[:, 3].astype(np.uint16) << 8)
    cab = raw[:, 4:].reshape(-1, CABINS, 5).astype(np.uint16)
    n = raw.shape[0]
    da = np.empty((n, CAPSULE_SAMPLES), np.uint16)
    da[:, 0::2] = cab[:, :, 0] | (cab[:, :, 1] << 8)
    da[:, 1::2] = cab[:, :, 2] | (cab[:, :, 3] << 8)
    off = np.empty((n, CAPSULE_SAMPLES), np.uint16)
    off[:, 0::2] = cab[:, :, 4] & 0xF
    off[:, 1::2] = cab[:, :, 4] >> 4
    off |= (da & 0x3) << 4
    return ok, (word & 0x7FFF).astype(np.int64), (word & 0x8000) != 0, da & 0xFFFC, off


def decode_capsule(b: bytes) -> Capsule:
    if len(b) != CAPSULE_BYTES:
        raise ProtocolError(f"capsule is 84 bytes, got {len(b)}")
    if not capsule_sync_ok(b[0], b[1]):
        raise ProtocolError(f"capsule sync nibbles {b[0] >> 4:x}{b[1] >> 4:x}, expected a5")
    ok, start, new, dist, off = decode_capsules(np.frombuffer(b, np.uint8).reshape(1, CAPSULE_BYTES))
    if not ok[0]:
        raise ProtocolError("capsule checksum mismatch")
    return Capsule(int(start[0]), bool(new[0]), dist[0], off[0])


def interpolate_capsules(start_q6: np.ndarray, offset_q3: np.ndarray) -> np.ndarray:
    """Sample angles (q6, float) of capsules 0..N-2 from the start angles of 0..N-1: each
    capsule's 32 samples spread evenly up to its successor's start, less their offsets
    (``offset_q3``: (N-1)×32, the offsets of capsules 0..N-2)."""
    diff = np.mod(start_q6[1:] - start_q6[:-1], FULL_CIRCLE_Q6)
    nominal = start_q6[:-1, None] + diff[:, None] * (_K32 / CAPSULE_SAMPLES)
    return np.mod(nominal - offset_q3 * 8.0, FULL_CIRCLE_Q6)


def capsule_points(prev: Capsule, cur: Capsule) -> tuple[np.ndarray, np.ndarray]:
    """The 32 samples of ``prev`` (angle_q6 as float in [0, 360·64), dist_q2), with ``cur``'s
    start angle closing the interpolation."""
    starts = np.array([prev.start_angle_q6, cur.start_angle_q6], np.int64)
    return interpolate_capsules(starts, prev.offset_q3[None, :])[0], prev.dist_q2


_K32 = np.arange(CAPSULE_SAMPLES, dtype=np.float64)
