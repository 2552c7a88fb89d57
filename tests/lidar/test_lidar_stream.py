"""Revolutions out of byte streams: exact values, resynchronisation, no exceptions on garbage."""

from __future__ import annotations

import numpy as np
import pytest
from synth import chunks, express_bytes, revolutions, standard_bytes

from dompi import rplidar as P
from services.lidar.stream import ExpressStream, StandardStream

PER_REV = 800


def feed_all(stream, data: bytes, seed: int = 1):
    rng = np.random.default_rng(seed)
    out = []
    for chunk in chunks(data, rng):
        out += stream.feed(chunk)
    return out


def rev_slices(angle_q6):
    """Index ranges of each revolution in the synthetic sample sequence."""
    starts = np.flatnonzero(np.concatenate(([True], angle_q6[1:] < angle_q6[:-1])))
    return list(zip(starts[:-1], starts[1:]))


def test_standard_stream_gives_every_whole_revolution_exactly():
    a, d = revolutions(5, 200)
    raw, _ = standard_bytes(a, d)
    revs = feed_all(StandardStream(), raw)
    sl = rev_slices(a)
    assert len(revs) == len(sl)              # the stream opens on a start; the last is still open
    for rev, (lo, hi) in zip(revs, sl):
        assert np.array_equal(rev.angle_deg, a[lo:hi] / 64.0)
        assert np.array_equal(rev.dist_mm, d[lo:hi].astype(float))


def test_express_stream_gives_every_whole_revolution_exactly():
    a, d = revolutions(5, PER_REV)
    revs = feed_all(ExpressStream(), express_bytes(a, d))
    sl = rev_slices(a)
    # the first revolution may be cut by the scan start; the last waits for its successor
    assert len(revs) >= 3
    for rev in revs:
        lo = int(np.argmin(np.abs(a - rev.angle_deg[0] * 64)))
        n = len(rev.angle_deg)
        assert np.abs(rev.angle_deg - a[lo: lo + n] / 64.0).max() <= 1 / 64
        assert np.array_equal(rev.dist_mm, d[lo: lo + n].astype(float))
        assert n in {hi - lo_ for lo_, hi in sl}


@pytest.mark.parametrize("mode", ["standard", "express"])
def test_damage_costs_only_its_own_revolution(mode):
    a, d = revolutions(6, 200 if mode == "standard" else PER_REV, seed=3)
    raw = bytearray(standard_bytes(a, d)[0] if mode == "standard" else express_bytes(a, d))
    sl = rev_slices(a)
    per_sample = 5 if mode == "standard" else 84 / 32
    lo, hi = sl[2]                                    # damage the middle of revolution 2
    at = int((lo + (hi - lo) // 2) * per_sample)
    rng = np.random.default_rng(9)
    for i in range(at, at + 11):
        raw[i] ^= int(rng.integers(1, 256))
    stream = StandardStream() if mode == "standard" else ExpressStream()
    revs = feed_all(stream, bytes(raw))
    firsts = [round(r.angle_deg[0] * 64) for r in revs]
    assert a[sl[2][0]] not in firsts                  # the damaged revolution is dropped
    for k in (3, 4):                                  # the following ones are complete and exact
        lo, hi = sl[k]
        rev = revs[firsts.index(a[lo])]
        assert len(rev.angle_deg) == hi - lo
        assert np.array_equal(rev.dist_mm, d[lo:hi].astype(float))
    c = stream.counters
    assert c.damaged_revolutions >= 1 and c.resync_bytes > 0
    assert (c.bad_nodes if mode == "standard" else c.bad_capsules) >= 1


@pytest.mark.parametrize("cls", [StandardStream, ExpressStream])
def test_leftover_bytes_before_the_stream_are_skipped(cls):
    a, d = revolutions(4, 200 if cls is StandardStream else PER_REV)
    body = standard_bytes(a, d)[0] if cls is StandardStream else express_bytes(a, d)
    junk = bytes(np.random.default_rng(4).integers(0, 256, 37, dtype=np.uint8))
    stream = cls()
    revs = feed_all(stream, junk + body)
    assert len(revs) >= 2 and stream.counters.resync_bytes > 0


@pytest.mark.parametrize("cls", [StandardStream, ExpressStream])
def test_random_bytes_never_raise(cls):
    rng = np.random.default_rng(5)
    stream = cls()
    for _ in range(200):
        stream.feed(bytes(rng.integers(0, 256, int(rng.integers(1, 500)), dtype=np.uint8)))
    c = stream.counters
    assert c.bytes > 10_000 and c.resync_bytes > 0
    # a valid stream afterwards is still understood
    a, d = revolutions(4, 200 if cls is StandardStream else PER_REV)
    body = standard_bytes(a, d)[0] if cls is StandardStream else express_bytes(a, d)
    assert len(feed_all(stream, body)) >= 1
