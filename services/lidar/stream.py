"""Byte streams to revolutions, with resynchronisation: pure, no I/O, fed whatever the port
returned. Damage (a node failing its check bits, a capsule failing its sync nibbles or checksum)
costs the revolution it happened in, never the following ones; the first partial revolution after
a start is never reported."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dompi import rplidar as P

LOCK_NODES = 4          # consecutive valid nodes needed to trust the alignment after a resync


@dataclass
class Revolution:
    angle_deg: np.ndarray     # clockwise, device frame, in [0, 360)
    dist_mm: np.ndarray       # 0 where the device had no return
    quality: np.ndarray       # 0..63 (express mode: 47 for a return, 0 without)


@dataclass
class StreamCounters:
    bytes: int = 0
    samples: int = 0
    bad_nodes: int = 0            # failed the S/¬S or check-bit test
    bad_capsules: int = 0         # failed the sync nibbles or the checksum
    resync_bytes: int = 0         # bytes skipped to find the alignment again
    revolutions: int = 0
    damaged_revolutions: int = 0  # dropped because damage fell inside them
    short_revolutions: int = 0    # dropped: far fewer samples than the usual revolution


class RevolutionAssembler:
    """Samples in device order; a revolution closes when the next one starts."""

    def __init__(self, counters: StreamCounters, min_fraction: float = 0.8):
        self.c = counters
        self.min_fraction = min_fraction
        self._parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self._n = 0
        self._started = False          # a start was seen: the accumulation is a whole revolution
        self._damaged = False
        self._typical = 0
        self._last_angle = -1.0

    def damage(self) -> None:
        self._damaged = True

    def add(self, angle_deg, dist_mm, quality, start=None) -> list[Revolution]:
        """``start[k]`` marks the first sample of a revolution; without it a revolution starts
        where the angle falls back past 0° (express mode)."""
        if start is None:
            prev = np.concatenate(([self._last_angle], angle_deg[:-1]))
            start = angle_deg < prev - 180.0
        if len(angle_deg):
            self._last_angle = float(angle_deg[-1])
        out: list[Revolution] = []
        cuts = np.flatnonzero(start)
        lo = 0
        for cut in cuts:
            self._append(angle_deg[lo:cut], dist_mm[lo:cut], quality[lo:cut])
            rev = self._close()
            if rev is not None:
                out.append(rev)
            lo = cut
        self._append(angle_deg[lo:], dist_mm[lo:], quality[lo:])
        return out

    def _append(self, a, d, q) -> None:
        if len(a):
            self._parts.append((a, d, q))
            self._n += len(a)

    def _close(self) -> Revolution | None:
        parts, n, whole, damaged = self._parts, self._n, self._started, self._damaged
        self._parts, self._n, self._started, self._damaged = [], 0, True, False
        if not whole or n == 0:
            return None
        if damaged:
            self.c.damaged_revolutions += 1
            return None
        if self._typical and n < self.min_fraction * self._typical:
            self.c.short_revolutions += 1
            return None
        self._typical = n if not self._typical else max(n, int(0.9 * self._typical + 0.1 * n))
        self.c.revolutions += 1
        return Revolution(np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]),
                          np.concatenate([p[2] for p in parts]))

    @property
    def pending(self) -> int:
        """Samples of the revolution now accumulating (measured after the last one closed)."""
        return self._n

    def reset(self) -> None:
        """A new scan began: whatever was accumulating is not a whole revolution."""
        self._parts, self._n, self._started, self._damaged = [], 0, False, False
        self._last_angle = -1.0


class StandardStream:
    """SCAN mode: a stream of 5-byte nodes with no frame sync; the check bits are the sync."""

    def __init__(self):
        self.counters = StreamCounters()
        self.revs = RevolutionAssembler(self.counters)
        self._buf = bytearray()
        self._locked = True

    def feed(self, data: bytes) -> list[Revolution]:
        self.counters.bytes += len(data)
        self._buf += data
        out: list[Revolution] = []
        while len(self._buf) >= P.NODE_BYTES:
            n = len(self._buf) // P.NODE_BYTES
            raw = np.frombuffer(bytes(self._buf[: n * P.NODE_BYTES]), np.uint8).reshape(n, P.NODE_BYTES)
            start, quality, angle_q6, dist_q2, valid = P.decode_nodes(raw)
            if not self._locked:
                if n < LOCK_NODES:
                    break
                if valid[:LOCK_NODES].all():
                    self._locked = True
                else:
                    del self._buf[0]
                    self.counters.resync_bytes += 1
                    continue
            good = n if valid.all() else int(np.argmin(valid))
            if good:
                self.counters.samples += good
                out += self.revs.add(angle_q6[:good] / 64.0, dist_q2[:good] / 4.0, quality[:good],
                                     start[:good])
                del self._buf[: good * P.NODE_BYTES]
            if good < n:                       # a bad node: slide one byte and re-lock
                self.counters.bad_nodes += 1
                self.revs.damage()
                del self._buf[0]
                self.counters.resync_bytes += 1
                self._locked = False
        return out


    def pending_samples(self) -> int:
        """Samples received but in no revolution yet (see ExpressStream.pending_samples)."""
        return self.revs.pending + len(self._buf) // P.NODE_BYTES


class ExpressStream:
    """EXPRESS_SCAN (legacy capsuled) mode: 84-byte capsules, each decoded once its successor
    has arrived (the successor's start angle closes the interpolation). Every whole capsule in
    hand is checked and decoded in one vectorised pass."""

    def __init__(self):
        self.counters = StreamCounters()
        self.revs = RevolutionAssembler(self.counters)
        self._buf = bytearray()
        self._prev: tuple[int, np.ndarray, np.ndarray] | None = None   # start, dist, offset

    def feed(self, data: bytes) -> list[Revolution]:
        self.counters.bytes += len(data)
        self._buf += data
        out: list[Revolution] = []
        while len(self._buf) >= P.CAPSULE_BYTES:
            n = len(self._buf) // P.CAPSULE_BYTES
            raw = np.frombuffer(bytes(self._buf[: n * P.CAPSULE_BYTES]), np.uint8).reshape(n, P.CAPSULE_BYTES)
            ok, start, new_scan, dist, offset = P.decode_capsules(raw)
            good = n if ok.all() else int(np.argmin(ok))
            if good:
                new = np.flatnonzero(new_scan[:good])
                lo = 0
                for cut in list(new) + [good]:
                    if cut > lo:
                        out += self._take(start[lo:cut], dist[lo:cut], offset[lo:cut])
                    if cut < good:                          # a new scan began: no predecessor
                        self.revs.reset()
                        self._prev = (int(start[cut]), dist[cut], offset[cut])
                        lo = cut + 1
                del self._buf[: good * P.CAPSULE_BYTES]
            if good < n:
                self._resync()
        return out

    def pending_samples(self) -> int:
        """Samples received but in no revolution yet: the one accumulating, the capsule held for
        its successor, and the bytes of a capsule not yet whole. The last closed revolution's
        last sample was measured this many sample periods before the newest byte arrived."""
        held = P.CAPSULE_SAMPLES if self._prev is not None else 0
        return self.revs.pending + held + len(self._buf) * P.CAPSULE_SAMPLES // P.CAPSULE_BYTES

    def _take(self, start, dist, offset) -> list[Revolution]:
        if self._prev is None:
            self._prev = (int(start[0]), dist[0], offset[0])
            start, dist, offset = start[1:], dist[1:], offset[1:]
            if not len(start):
                return []
        p_start, p_dist, p_off = self._prev
        starts = np.concatenate(([p_start], start))
        dists = np.concatenate((p_dist[None], dist[:-1]))
        offs = np.concatenate((p_off[None], offset[:-1]))
        self._prev = (int(start[-1]), dist[-1], offset[-1])
        angle_q6 = P.interpolate_capsules(starts, offs).ravel()
        d = dists.ravel()
        self.counters.samples += len(d)
        return self.revs.add(angle_q6 / 64.0, d / 4.0, np.where(d > 0, 47, 0).astype(np.uint8))

    def _resync(self) -> None:
        """Drop bytes up to the next plausible capsule start; the capsule before the damage has
        lost its successor, so its samples go too."""
        self.counters.bad_capsules += 1
        self.revs.damage()
        self._prev = None
        skip = 1
        buf = self._buf
        while skip < len(buf) - 1 and not P.capsule_sync_ok(buf[skip], buf[skip + 1]):
            skip += 1
        del buf[:skip]
        self.counters.resync_bytes += skip
