"""The RPLIDAR byte layouts: requests, descriptors, nodes, capsules, info and health."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from dompi import rplidar as P


def test_requests_match_the_published_bytes():
    assert P.request(P.STOP) == bytes.fromhex("a525")
    assert P.request(P.GET_HEALTH) == bytes.fromhex("a552")
    assert P.express_scan_request() == bytes.fromhex("a58205000000000022")
    assert P.motor_pwm_request(660) == bytes((0xA5, 0xF0, 0x02, 0x94, 0x02, 0xA5 ^ 0xF0 ^ 0x02 ^ 0x94 ^ 0x02))
    with pytest.raises(ValueError):
        P.motor_pwm_request(2000)


def test_descriptors_match_the_published_bytes():
    assert P.SCAN_DESCRIPTOR == bytes.fromhex("a55a0500004081")
    assert P.EXPRESS_DESCRIPTOR == bytes.fromhex("a55a5400004082")
    d = P.parse_descriptor(bytes.fromhex("a55a0300000006"))
    assert d == P.Descriptor(3, P.MODE_SINGLE, P.TYPE_HEALTH)
    with pytest.raises(P.ProtocolError):
        P.parse_descriptor(bytes.fromhex("a55b0300000006"))


def test_parse_request_checks_the_checksum():
    raw = P.motor_pwm_request(500)
    assert P.parse_request(raw) == (P.SET_MOTOR_PWM, (500).to_bytes(2, "little"), len(raw))
    assert P.parse_request(raw[:4]) is None
    with pytest.raises(P.ProtocolError):
        P.parse_request(raw[:-1] + bytes((raw[-1] ^ 1,)))


def test_info_and_health():
    info = P.DeviceInfo(0x2C, (1, 29), 7, "00" * 15 + "AB")
    assert P.parse_info(P.encode_info(info)) == info and info.supports_express
    assert not P.DeviceInfo(0x18, (1, 16), 5, "00" * 16).supports_express
    h = P.parse_health(bytes.fromhex("020180"))
    assert h.status == P.HEALTH_ERROR and h.error_code == 0x8001 and h.name == "error"
    with pytest.raises(P.ProtocolError):
        P.parse_health(bytes.fromhex("030000"))


@given(st.lists(st.tuples(st.booleans(), st.integers(0, 63), st.integers(0, P.FULL_CIRCLE_Q6 - 1),
                          st.integers(0, 0xFFFF)), min_size=1, max_size=50))
def test_nodes_round_trip(nodes):
    s, q, a, d = (np.array(col) for col in zip(*nodes))
    raw = np.frombuffer(P.encode_nodes(s, q, a, d), np.uint8).reshape(-1, 5)
    start, quality, angle, dist, valid = P.decode_nodes(raw)
    assert valid.all()
    assert (start == s).all() and (quality == q).all() and (angle == a).all() and (dist == d).all()


def test_node_check_bits_catch_a_bad_node():
    raw = np.frombuffer(P.encode_nodes(np.array([1, 0]), np.array([10, 10]), np.array([0, 64]),
                                       np.array([4000, 4000])), np.uint8).reshape(2, 5).copy()
    raw[0, 0] |= 0b11          # S and ¬S both set
    raw[1, 1] &= 0xFE          # check bit cleared
    assert not P.decode_nodes(raw)[4].any()


def test_capsule_round_trip_and_interpolation():
    dist_q2 = np.arange(32) * 400 + 1000
    offsets = np.zeros(32, int)
    offsets[5] = 37                       # a 4.625° offset on one sample, both nibbles used
    a = P.encode_capsule(100 * 64, True, dist_q2, offsets)
    b = P.encode_capsule(110 * 64, False, dist_q2, offsets)
    ca, cb = P.decode_capsule(a), P.decode_capsule(b)
    assert ca.new_scan and not cb.new_scan and ca.start_angle_q6 == 6400
    assert (ca.dist_q2 == (dist_q2 & 0xFFFC)).all() and (ca.offset_q3 == offsets).all()
    angle, dist = P.capsule_points(ca, cb)
    expected = 100.0 + 10.0 * np.arange(32) / 32
    expected[5] -= 37 / 8
    assert np.allclose(angle / 64.0, expected)
    # across 360°: 355° then 5° is a 10° step, not -350°
    w1 = P.decode_capsule(P.encode_capsule(355 * 64, False, dist_q2, np.zeros(32, int)))
    w2 = P.decode_capsule(P.encode_capsule(5 * 64, False, dist_q2, np.zeros(32, int)))
    angle, _ = P.capsule_points(w1, w2)
    assert np.allclose(angle / 64.0, np.mod(355.0 + 10.0 * np.arange(32) / 32, 360.0))


def test_capsule_damage_is_detected():
    raw = bytearray(P.encode_capsule(0, False, np.full(32, 4000), np.zeros(32, int)))
    raw[40] ^= 0x10
    with pytest.raises(P.ProtocolError, match="checksum"):
        P.decode_capsule(bytes(raw))
    raw = bytearray(P.encode_capsule(0, False, np.full(32, 4000), np.zeros(32, int)))
    raw[0] = 0xB0 | (raw[0] & 0xF)
    with pytest.raises(P.ProtocolError, match="sync"):
        P.decode_capsule(bytes(raw))
