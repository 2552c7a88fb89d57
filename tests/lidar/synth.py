"""Device byte streams written with the protocol encoders, for the stream tests."""

from __future__ import annotations

import numpy as np

from dompi import rplidar as P


def revolutions(n_revs: int, per_rev: int, seed: int = 0):
    """Angles (exact q6 steps, wrapping) and distances (whole mm) for n revolutions."""
    rng = np.random.default_rng(seed)
    step_q6 = P.FULL_CIRCLE_Q6 / (per_rev + 0.37)    # the grid drifts a little every revolution
    m = np.arange(n_revs * per_rev)
    angle_q6 = np.round(np.mod(17.0 + m * step_q6, P.FULL_CIRCLE_Q6)).astype(int) % P.FULL_CIRCLE_Q6
    dist_mm = rng.integers(150, 12000, size=len(m))
    dist_mm[rng.random(len(m)) < 0.05] = 0
    return angle_q6, dist_mm


def standard_bytes(angle_q6, dist_mm) -> tuple[bytes, np.ndarray]:
    start = np.concatenate(([True], angle_q6[1:] < angle_q6[:-1]))
    return P.encode_nodes(start, np.where(dist_mm > 0, 47, 0), angle_q6, dist_mm * 4), start


def express_bytes(angle_q6, dist_mm) -> bytes:
    out = []
    for j in range(0, len(angle_q6) - 31, 32):
        out.append(P.encode_capsule(int(angle_q6[j]), j == 0, dist_mm[j: j + 32] * 4, np.zeros(32, int)))
    return b"".join(out)


def chunks(data: bytes, rng: np.random.Generator):
    i = 0
    while i < len(data):
        n = int(rng.integers(1, 300))
        yield data[i: i + n]
        i += n
