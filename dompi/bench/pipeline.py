"""``dompi bench pipeline``: latency through the live simulated stack, every service its own
process over the router, the robot driving a scenario.

Measured in this process, on arrival: a scan's age (its stamp is the revolution's close), the
tracks that carry that scan's stamp, and the first cmd_vel planned from those tracks
(``CmdVel.source_stamp``): scan→tracks and scan→cmd_vel, p50 / p99 / max. The base bridge
measures its own stage, from a scan's arrival to the safety layer's command on CAN (the frame is
sent at once when the scan changes the command), and reports it in its stats. Writes JSON."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from ..launch.children import say
from ..launch.monitor import Monitor
from ..launch.up import Stack, UpOptions
from ..msgs import CmdVel, LocalPlan, Scan, Tracks
from ..node import Node
from ..planning import Status
from ..tools.stats import query_stats


def _stats(xs: list[float]) -> dict:
    if not xs:
        return {"n": 0}
    a = np.asarray(xs) * 1e3
    return {"n": len(a), "p50_ms": float(np.percentile(a, 50)), "p99_ms": float(np.percentile(a, 99)),
            "max_ms": float(a.max()), "mean_ms": float(a.mean())}


def _bridge_stage(stats: dict) -> dict:
    """The bridge's scan-arrival → safety-limited command on CAN, from its stats."""
    lat = (stats.get("safety") or {}).get("scan_to_can_ms")
    if not lat:
        return {"n": 0}
    return {"n": lat["n"], "p50_ms": lat["p50"], "p99_ms": lat["p99"], "max_ms": lat["max"]}


def run(args) -> int:
    stack = Stack(UpOptions(port=0, scenario=args.scenario, seed=args.seed, quiet=True))
    stack.start()
    node = Node("bench_pipeline", stack.cfg, robot=stack.robot, router=stack.endpoint)
    monitor = Monitor(node, stack.services, (stack.cfg.footprint.length_m, stack.cfg.footprint.width_m))
    scan_age, to_tracks, to_cmd, cycle = [], [], [], []
    cmd_times: list[float] = []
    seen_sources: set[float] = set()
    node.subscribe("scan", Scan, lambda m: scan_age.append(node.arrival_time - m.stamp), depth=32)
    node.subscribe("tracks", Tracks, lambda m: to_tracks.append(node.arrival_time - m.stamp), depth=32)

    def on_cmd(m: CmdVel) -> None:
        if m.source_stamp > 0 and m.source_stamp not in seen_sources:
            seen_sources.add(m.source_stamp)
            to_cmd.append(node.arrival_time - m.source_stamp)
            cmd_times.append(m.source_stamp)

    node.subscribe("cmd_vel", CmdVel, on_cmd, depth=64)
    node.subscribe("local_plan", LocalPlan, lambda m: cycle.append(m.cycle_ms / 1e3), depth=64)
    node.start()
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if monitor.ready_for_goal():
                break
            time.sleep(0.05)
        else:
            say("bench pipeline: the stack did not become ready in 120 s")
            return 1
        for lst in (scan_age, to_tracks, to_cmd, cycle, cmd_times):
            lst.clear()
        monitor.send_goal(*stack.goal)
        t0 = time.monotonic()
        while time.monotonic() - t0 < args.duration:
            if Status.of(monitor.seen.status) is Status.GOAL_REACHED:
                break
            time.sleep(0.1)
        elapsed = time.monotonic() - t0
        bridge_stats = query_stats(node.session, stack.robot, "base_bridge") or {}
    finally:
        node.close()
        stack.stop()
    result = {"scenario": stack.scenario_name, "duration_s": elapsed, "planner_rate_hz": 20.0,
              "scan_age_at_arrival": _stats(scan_age), "scan_to_tracks": _stats(to_tracks),
              "scan_to_cmd_vel": _stats(to_cmd), "planner_cycle": _stats(cycle),
              "scan_to_safety_can": _bridge_stage(bridge_stats),
              "collided": monitor.seen.collided,
              "scan_to_cmd_vel_series": [[round(t - cmd_times[0], 3), round(1e3 * d, 2)]
                                         for t, d in zip(cmd_times, to_cmd)] if cmd_times else [],
              "min_distance_m": monitor.seen.min_gap_m if math.isfinite(monitor.seen.min_gap_m) else None}
    print(f"{'stage':22} {'n':>5} {'p50':>8} {'p99':>8} {'max':>8}")
    for key in ("scan_age_at_arrival", "scan_to_tracks", "scan_to_cmd_vel", "planner_cycle",
                "scan_to_safety_can"):
        r = result[key]
        if r["n"]:
            print(f"{key:22} {r['n']:5d} {r['p50_ms']:6.1f}ms {r['p99_ms']:6.1f}ms {r['max_ms']:6.1f}ms")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0
