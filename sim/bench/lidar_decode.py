"""``dompi bench lidar``: what one revolution costs the driver, from bytes to a Scan.

Decodes revolutions from bytes the protocol encoders wrote (express: 800 samples in 25 capsules;
standard: 200 nodes), fed in 256-byte reads as a serial port delivers them or a revolution at a
time, and times the stream
parser and the robot-frame scan builder separately. Prints a table and writes JSON."""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

import numpy as np

from dompi import rplidar as P
from services.lidar.params import LidarParams
from services.lidar.scan_builder import ScanBuilder
from services.lidar.stream import ExpressStream, StandardStream


def _revolution_bytes(mode: str, per_rev: int, n_revs: int) -> bytes:
    rng = np.random.default_rng(0)
    m = np.arange(n_revs * per_rev)
    angle_q6 = np.round(np.mod(m * P.FULL_CIRCLE_Q6 / (per_rev + 0.3), P.FULL_CIRCLE_Q6)).astype(int) % P.FULL_CIRCLE_Q6
    dist = rng.integers(150, 12000, len(m))
    if mode == "standard":
        start = np.concatenate(([True], angle_q6[1:] < angle_q6[:-1]))
        return P.encode_nodes(start, np.full(len(m), 47), angle_q6, dist * 4)
    return b"".join(P.encode_capsule(int(angle_q6[j]), j == 0, dist[j: j + 32] * 4, np.zeros(32, int))
                    for j in range(0, len(m) - 31, 32))


def measure(mode: str, per_rev: int, read_bytes: int = 256, n_revs: int = 60) -> dict:
    data = _revolution_bytes(mode, per_rev, n_revs)
    stream = ExpressStream() if mode == "express" else StandardStream()
    builder = ScanBuilder(LidarParams())
    per_rev_bytes = len(data) / n_revs
    parse_ms, build_ms, samples = [], [], []
    acc = 0.0
    for i in range(0, len(data), read_bytes):
        t0 = time.perf_counter()
        revs = stream.feed(data[i: i + read_bytes])
        acc += time.perf_counter() - t0
        for rev in revs:
            parse_ms.append(acc * 1e3)
            acc = 0.0
            t1 = time.perf_counter()
            builder.build(rev, 0.0, 0.1)
            build_ms.append((time.perf_counter() - t1) * 1e3)
            samples.append(len(rev.angle_deg))
    parse_ms, build_ms = parse_ms[2:], build_ms[2:]     # the first ones pay for warm-up
    q = lambda xs, p: float(np.percentile(xs, p))  # noqa: E731
    return {"mode": mode, "read_bytes": read_bytes, "samples_per_revolution": statistics.median(samples),
            "bytes_per_revolution": per_rev_bytes, "revolutions": len(parse_ms),
            "parse_ms_p50": q(parse_ms, 50), "parse_ms_p99": q(parse_ms, 99),
            "build_ms_p50": q(build_ms, 50), "build_ms_p99": q(build_ms, 99)}


def run(args) -> int:
    results = [measure("express", 800, 256), measure("express", 800, 2100),
               measure("standard", 200, 256), measure("standard", 200, 1000)]
    print(f"{'mode':9} {'read B':>6} {'samples':>7} {'bytes':>6} {'parse p50':>10} {'parse p99':>10} {'scan p50':>9} {'scan p99':>9}")
    for r in results:
        print(f"{r['mode']:9} {r['read_bytes']:6d} {r['samples_per_revolution']:7.0f} {r['bytes_per_revolution']:6.0f} "
              f"{r['parse_ms_p50']:8.3f}ms {r['parse_ms_p99']:8.3f}ms {r['build_ms_p50']:7.3f}ms {r['build_ms_p99']:7.3f}ms")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps({"results": results}, indent=2))
    return 0
