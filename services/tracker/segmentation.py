"""Scan to segments: consecutive returns split where the gap grows beyond what the range allows.

A breakpoint falls between neighbouring valid returns farther apart than
``gap_base_m + gap_range_factor × range`` (adaptive: beams spread with range), and where more than
``max_missing`` beams in a row returned nothing. A segment end is flagged occluded when the beam
just beyond it returned closer to the sensor: something in front hides part of the object, so its
visible extent is truncated.
Segments reaching past ``max_range_m`` are left out whole rather than cut at it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dompi.msgs import Scan

from .params import SegmentationParams


@dataclass
class Segment:
    points: np.ndarray       # n×2, odom frame
    ranges: np.ndarray       # n
    indices: np.ndarray      # n beam indices
    occluded_start: bool
    occluded_end: bool


def scan_points(scan: Scan, pose) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World (odom) points of a scan taken at ``pose``; ranges; valid mask."""
    x, y, th = pose
    r = scan.ranges.astype(np.float64)
    ang = scan.angle_min + scan.angle_increment * np.arange(len(r)) + th
    valid = np.isfinite(r)
    rr = np.where(valid, r, 0.0)
    return np.column_stack([x + rr * np.cos(ang), y + rr * np.sin(ang)]), r, valid


def beams_within(scan: Scan, bearing: float, half: float) -> np.ndarray:
    """Indices of the beams within ``half`` rad of ``bearing`` (rad, in the scan's frame), the
    inverse of :func:`scan_points`' angle grid: the nearest beam where none falls inside, round
    the seam of a whole revolution, none outside a partial scan's field of view."""
    n, inc = len(scan.ranges), scan.angle_increment
    if n == 0 or inc == 0.0:
        return np.zeros(0, np.int64)
    mid = ((bearing - scan.angle_min) / inc) % (2 * math.pi / abs(inc))
    w = half / abs(inc)
    beams = np.arange(math.ceil(mid - w), math.floor(mid + w) + 1)
    if len(beams) == 0:
        beams = np.array([round(mid)])
    if n * abs(inc) >= 2 * math.pi - 1e-9:
        beams %= n                          # a whole revolution: round past its seam
    return beams[(beams >= 0) & (beams < n)]


def segment(scan: Scan, pose, p: SegmentationParams) -> list[Segment]:
    # Segmented on every return, then cut at ``max_range_m``: a segment that runs on past the cut
    # (a wall going away) is dropped whole, since its visible end is the cut, not the object's,
    # and slides along it as the robot moves (a phantom walking at the edge of the range).
    pts, r, valid = scan_points(scan, pose)
    n = len(r)
    v = np.nonzero(valid)[0]
    if len(v) == 0:
        return []
    # Consecutive valid returns (wrapping round the revolution): a break where more beams than
    # ``max_missing`` are missing between them (a single dropout must not split a person in
    # two; two people abreast 9 m out with 0.19 m between them leave only two empty beams, and
    # the gap between their edge returns is under the range's allowance, which is for range
    # noise; a person split by two dropouts in a row is rejoined by the tracker's detect()), or
    # where they lie farther apart than the range allows.
    nxt = np.roll(v, -1)
    missing = (nxt - v - 1) % n
    gap = np.hypot(*(pts[nxt] - pts[v]).T)
    thresh = p.gap_base_m + p.gap_range_factor * np.minimum(r[v], r[nxt])
    brk = (missing > p.max_missing) | (gap > thresh)
    if len(v) == 1:
        brk[:] = True
    if not brk.any():  # one object all round: cut anywhere
        brk[-1] = True
    # segments run from the return after a break to the next break
    ends = np.nonzero(brk)[0]
    starts = (ends + 1) % len(v)
    out = []
    for s0, e0 in zip(np.roll(starts, 1), ends):
        idx = v[s0:e0 + 1] if s0 <= e0 else np.concatenate([v[s0:], v[:e0 + 1]])
        if len(idx) < p.min_points or r[idx].max() > p.max_range_m:
            continue
        first, last = idx[0], idx[-1]
        before, after = (first - 1) % n, (last + 1) % n
        occ_start = bool(valid[before] and r[before] < r[first])
        occ_end = bool(valid[after] and r[after] < r[last])
        out.append(Segment(pts[idx], r[idx], idx, occ_start, occ_end))
    return out
