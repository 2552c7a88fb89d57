"""``dompi bench safety``: what one safety check costs, per command, on 800-beam scans.

Scenes are drawn at random (a room of random size, a few posts, the robot somewhere inside), as
are the requests (straight, arcs, turns in place, reverse) and the tracked people; each check is
``SafetyLayer.limit`` as the base bridge calls it, timed alone, after the kernels are compiled.
Also timed: taking a scan in (``on_scan``) and building what the ``safety`` topic carries
(field outline and triggers). Prints p50 / p99 / max and writes JSON."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from ..config import load
from ..msgs import Scan, Track
from ..planning import Footprint
from ..safety import SafetyLayer, SafetyParams


def _room_scan(rng: np.random.Generator, beams: int, stamp: float) -> Scan:
    half_x, half_y = rng.uniform(1.0, 6.0), rng.uniform(1.0, 6.0)
    cx, cy = rng.uniform(-0.5, 0.5) * half_x, rng.uniform(-0.5, 0.5) * half_y
    ang = -math.pi + 2 * math.pi / beams * np.arange(beams)
    c, s = np.cos(ang), np.sin(ang)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (half_x - cx) / c, (-half_x - cx) / c)
        ty = np.where(s > 0, (half_y - cy) / s, (-half_y - cy) / s)
    r = np.minimum(np.abs(tx), np.abs(ty))
    for _ in range(rng.integers(0, 6)):                 # posts
        px, py, pr = rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(0.05, 0.3)
        b = px * c + py * s
        disc = b * b - (px * px + py * py - pr * pr)
        hit = (disc > 0) & (b > 0)
        r = np.where(hit, np.minimum(r, b - np.sqrt(np.where(hit, disc, 0.0))), r)
    r = np.clip(r * (1 + rng.normal(0, 0.01, beams)), 0.0, 12.0)
    r[rng.random(beams) < 0.01] = np.inf
    return Scan(stamp=stamp, ranges=r.astype(np.float32), angle_min=-math.pi,
                angle_increment=2 * math.pi / beams)


def _stats(xs: list[float]) -> dict:
    a = np.asarray(xs) * 1e3
    return {"n": int(a.size), "p50_ms": float(np.percentile(a, 50)),
            "p99_ms": float(np.percentile(a, 99)), "max_ms": float(a.max()), "mean_ms": float(a.mean())}


def run(args) -> int:
    cfg = load()
    params = cfg.section("safety", SafetyParams)
    layer = SafetyLayer(params, Footprint.of(cfg.footprint))
    layer.warm_up()
    rng = np.random.default_rng(args.seed)
    checks, scans, reports = [], [], []
    actions: dict[str, int] = {}
    stamp = 1000.0
    for i in range(args.scenes):
        stamp += 0.1
        scan = _room_scan(rng, args.beams, stamp)
        t0 = time.perf_counter()
        layer.on_scan(scan, (0.0, 0.0, 0.0))
        scans.append(time.perf_counter() - t0)
        people = [Track(id=k, x=rng.uniform(-4, 4), y=rng.uniform(-4, 4), vx=rng.uniform(-1.5, 1.5),
                        vy=rng.uniform(-1.5, 1.5), radius=0.3, covariance=np.zeros((4, 4)),
                        hits=5, confirmed=True) for k in range(rng.integers(0, args.people + 1))]
        layer.on_tracks(people, stamp)
        for _ in range(args.commands):
            kind = rng.integers(4)
            v = 0.0 if kind == 2 else rng.uniform(-0.5, 1.0) if kind == 3 else rng.uniform(0.1, 1.0)
            w = 0.0 if kind == 0 else rng.uniform(-1.5, 1.5)
            pose = (rng.normal(0, 0.05), rng.normal(0, 0.05), rng.normal(0, 0.05))
            t0 = time.perf_counter()
            d = layer.limit(v, w, stamp + 0.02, pose, (v, w))
            checks.append(time.perf_counter() - t0)
            actions[d.action] = actions.get(d.action, 0) + 1
        t0 = time.perf_counter()
        layer.field_outline(v, w)
        layer.triggers(v, w)
        reports.append(time.perf_counter() - t0)
    result = {"beams": args.beams, "scenes": args.scenes, "commands_per_scene": args.commands,
              "max_people": args.people, "check": _stats(checks), "on_scan": _stats(scans),
              "report": _stats(reports), "actions": actions}
    print(f"safety check on {args.beams}-beam scans, {len(checks)} commands "
          f"(actions: {', '.join(f'{k} {v}' for k, v in sorted(actions.items()))})")
    print(f"{'stage':12} {'p50':>9} {'p99':>9} {'max':>9}")
    for key in ("check", "on_scan", "report"):
        r = result[key]
        print(f"{key:12} {r['p50_ms']:7.3f}ms {r['p99_ms']:7.3f}ms {r['max_ms']:7.3f}ms")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=2))
        print(f"wrote {args.json}")
    return 0
