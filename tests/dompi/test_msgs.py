"""Messages: every type round-trips; anything malformed gives DecodeError and nothing else."""

from __future__ import annotations

import math

import msgpack
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from dompi.msgs import (ALL_MESSAGES, SCHEMA_VERSION, CmdVel, DecodeError, EncodeError, Goal,
                        LocalPlan, Message, Scan, SimTruth, Track, Tracks, decode_any)
from dompi.msgs.codec import Array, Bool, Float, Int, ListOf, Str

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _float(spec: Float):
    lo = max(spec.lo, -1e9)
    hi = min(spec.hi, 1e9)
    values = st.floats(lo, hi, allow_nan=False, allow_infinity=False)
    return st.one_of(st.none(), values) if spec.optional else values


def _array(spec: Array, n: int):
    shape = tuple(n if s is None else s for s in spec.shape)
    dtype = np.dtype(spec.dtype)
    if dtype.kind == "f":
        lo, hi = max(spec.lo, -1e6), min(spec.hi, 1e6)
        elements = st.floats(lo, hi, width=dtype.itemsize * 8, allow_nan=False,
                             allow_infinity=False)
        if spec.allow_inf:
            elements = st.one_of(elements, st.just(math.inf))
    else:
        elements = st.integers(int(max(spec.lo, -(2**62))), int(min(spec.hi, 2**62)))
    return hnp.arrays(dtype, shape, elements=elements)


def record_strategy(cls, depth: int = 0):
    """Draw a valid instance of ``cls`` from its own field specs; every open dimension shares
    one length, which satisfies the cross-field rules (one intensity per range, ...)."""

    @st.composite
    def build(draw):
        n = draw(st.integers(0, 12))
        values = {}
        for name, spec in cls._field_specs().items():
            if isinstance(spec, Float):
                values[name] = draw(_float(spec))
            elif isinstance(spec, Int):
                values[name] = draw(st.integers(max(spec.lo, -(2**63)), min(spec.hi, 2**64 - 1)))
            elif isinstance(spec, Bool):
                values[name] = draw(st.booleans())
            elif isinstance(spec, Str):
                values[name] = draw(st.sampled_from(spec.choices) if spec.choices else
                                    st.text(st.characters(codec="utf-8"), max_size=spec.max_len))
            elif isinstance(spec, Array):
                values[name] = draw(_array(spec, n))
            elif isinstance(spec, ListOf):
                values[name] = draw(st.lists(record_strategy(spec.item, depth + 1), max_size=4))
            else:
                raise AssertionError(f"no strategy for {spec}")
        msg = cls(**values)
        assume(msg._consistency() is None)
        return msg

    return build()


any_message = st.sampled_from(ALL_MESSAGES).flatmap(record_strategy)


@SETTINGS
@given(any_message)
def test_every_message_round_trips(msg):
    payload = msg.encode()
    back = type(msg).decode(payload)
    assert back == msg, f"{type(msg).__name__} changed in a round trip"
    assert decode_any(payload) == msg
    assert Message.decode(payload) == msg
    assert back.encode() == payload, "re-encoding a decoded message must give the same bytes"


@SETTINGS
@given(any_message, st.data())
def test_truncated_payloads_raise_decode_error(msg, data):
    payload = msg.encode()
    cut = data.draw(st.integers(0, len(payload) - 1))
    with pytest.raises(DecodeError):
        type(msg).decode(payload[:cut])


@SETTINGS
@given(st.sampled_from(ALL_MESSAGES), st.binary(max_size=2000))
def test_random_bytes_raise_decode_error(cls, payload):
    with pytest.raises(DecodeError):
        cls.decode(payload)
    with pytest.raises(DecodeError):
        decode_any(payload)


@SETTINGS
@given(any_message, st.data())
def test_mutated_bytes_give_decode_error_or_a_valid_message(msg, data):
    payload = bytearray(msg.encode())
    for _ in range(data.draw(st.integers(1, 8))):
        i = data.draw(st.integers(0, len(payload) - 1))
        payload[i] = data.draw(st.integers(0, 255))
    try:
        back = type(msg).decode(bytes(payload))
    except DecodeError:
        return
    assert isinstance(back, type(msg))
    back.encode()  # whatever decodes must satisfy its own spec


msgpack_values = st.recursive(
    st.none() | st.booleans() | st.integers(-(2**63), 2**64 - 1) | st.floats() |
    st.text(max_size=10) | st.binary(max_size=40),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=5), inner,
                                                                max_size=4),
    max_leaves=12,
)


@SETTINGS
@given(any_message, st.data())
def test_structurally_mutated_maps_give_decode_error_or_a_valid_message(msg, data):
    body = msgpack.unpackb(msg.encode())
    field = data.draw(st.sampled_from(sorted(body)))
    action = data.draw(st.sampled_from(["replace", "delete", "add"]))
    if action == "replace":
        body[field] = data.draw(msgpack_values)
    elif action == "delete":
        del body[field]
    else:
        body[data.draw(st.text(min_size=1, max_size=8).filter(lambda k: k not in body))] = 1
    payload = msgpack.packb(body, use_bin_type=True)
    if action in ("delete", "add"):
        with pytest.raises(DecodeError):
            type(msg).decode(payload)
        return
    try:
        back = type(msg).decode(payload)
    except DecodeError:
        return
    back.encode()


def _body(msg) -> dict:
    return msgpack.unpackb(msg.encode())


def _reason(msg_cls, body) -> str:
    with pytest.raises(DecodeError) as err:
        msg_cls.decode(msgpack.packb(body, use_bin_type=True))
    return str(err.value)


def test_decode_errors_name_the_field_and_the_problem():
    body = _body(CmdVel(v=0.5))
    body["v"] = float("nan")
    assert _reason(CmdVel, body) == "CmdVel.v: must be finite, got nan"

    body = _body(Scan(ranges=np.ones(4, np.float32)))
    body["ranges"]["dtype"] = "<f8"
    assert "Scan.ranges: expected dtype <f4" in _reason(Scan, body)

    body = _body(Scan(ranges=np.ones(4, np.float32)))
    body["ranges"]["shape"] = [5]
    assert "needs 20 bytes, got 16" in _reason(Scan, body)

    body = _body(Tracks(tracks=[Track(covariance=np.eye(4))]))
    body["tracks"][0]["covariance"]["shape"] = [2, 8]
    assert "Tracks.tracks[0].covariance: expected shape 4×4" in _reason(Tracks, body)

    body = _body(CmdVel())
    body["_v"] = SCHEMA_VERSION + 1
    assert "schema version" in _reason(CmdVel, body)

    assert "expected a CmdVel message, got type tag 'Goal'" in _reason(CmdVel, _body(Goal()))

    body = _body(Scan(ranges=np.ones(4, np.float32)))
    body["ranges"]["data"] = np.array([1, 2, np.nan, 4], np.float32).tobytes()
    assert "contains NaN" in _reason(Scan, body)


def test_scan_accepts_inf_as_no_return_but_never_nan_or_negative():
    ok = Scan(ranges=np.array([1.0, np.inf, 2.0], np.float32))
    assert np.isinf(Scan.decode(ok.encode()).ranges[1])
    with pytest.raises(EncodeError, match="NaN"):
        Scan(ranges=np.array([1.0, np.nan], np.float32)).encode()
    with pytest.raises(EncodeError, match=r"values must lie in \[0.0"):
        Scan(ranges=np.array([-1.0], np.float32)).encode()


def test_cross_field_rules_are_enforced_both_ways():
    with pytest.raises(EncodeError, match="one per range"):
        Scan(ranges=np.ones(3, np.float32), intensities=np.ones(2, np.float32)).encode()
    with pytest.raises(EncodeError, match="one cost per sample"):
        LocalPlan(samples=np.zeros((2, 3, 3), np.float32), sample_costs=np.zeros(1, np.float32)).encode()
    body = _body(SimTruth(pedestrians=np.zeros((1, 5)), pedestrian_ids=np.array([1])))
    body["pedestrian_ids"] = {"dtype": "<i8", "shape": [0], "data": b""}
    assert "one id per pedestrian" in _reason(SimTruth, body)


def test_encode_rejects_bool_for_number_and_out_of_range_values():
    with pytest.raises(EncodeError, match="CmdVel.v: expected a number, got bool"):
        CmdVel(v=True).encode()
    with pytest.raises(EncodeError, match="Goal.tolerance: must be in"):
        Goal(tolerance=-1.0).encode()


def test_goal_theta_is_optional():
    assert Goal.decode(Goal(theta=None).encode()).theta is None
    assert Goal.decode(Goal(theta=1.5).encode()).theta == 1.5


@pytest.mark.parametrize("payload", [None, "text", 12, [1, 2]])
def test_non_bytes_payload_is_a_decode_error(payload):
    with pytest.raises(DecodeError):
        CmdVel.decode(payload)
