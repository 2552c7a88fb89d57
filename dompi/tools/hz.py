"""``dompi hz TOPIC``: rate, period jitter and stamp age of a topic, like ``ros2 topic hz``."""

from __future__ import annotations

import json
import statistics
import time
from collections import deque

import zenoh

from ..msgs import Message
from ..node import Node
from .stats import query_all_stats
from .topics import type_for


class RateMeter:
    """Arrival periods and stamp ages over a sliding window of the last ``window`` messages."""

    def __init__(self, window: int):
        self.arrivals: deque[float] = deque(maxlen=window + 1)
        self.ages: deque[float] = deque(maxlen=window)
        self.count = 0

    def add(self, arrival_monotonic: float, age_s: float) -> None:
        self.arrivals.append(arrival_monotonic)
        self.ages.append(age_s)
        self.count += 1

    def report(self) -> dict | None:
        if len(self.arrivals) < 2:
            return None
        periods = [b - a for a, b in zip(self.arrivals, list(self.arrivals)[1:])]
        mean = statistics.fmean(periods)
        return {
            "rate_hz": 1.0 / mean if mean > 0 else float("inf"),
            "period_min_s": min(periods),
            "period_max_s": max(periods),
            "period_std_s": statistics.pstdev(periods),
            "window": len(periods),
            "stamp_age_mean_ms": 1e3 * statistics.fmean(self.ages),
            "stamp_age_max_ms": 1e3 * max(self.ages),
            "messages": self.count,
        }


DROP_WORDS = ("damaged", "dropped", "short", "malformed", "resync", "bad", "failures", "stalls")


def publisher_drops(session, robot: str, topic: str, timeout_s: float = 0.8) -> str:
    """What the nodes publishing ``topic`` say they dropped before publishing (a lidar's damaged
    revolutions, resynchronised bytes), from their stats queryables; "" when none answer."""
    parts = []
    try:
        every = query_all_stats(session, robot, timeout_s)
    except zenoh.ZError:          # no answer is not an error for hz
        return ""
    for stats in every:
        if topic not in stats.get("published", {}):
            continue
        drops = {f"{k}": v for group in stats.values() if isinstance(group, dict)
                 for k, v in group.items() if isinstance(v, int) and not isinstance(v, bool)
                 and any(w in k for w in DROP_WORDS)}
        if drops:
            parts.append(f"{stats.get('node', '?')}: " + " ".join(f"{k} {v}" for k, v in sorted(drops.items())))
    return " | ".join(parts)


def format_report(r: dict, dropped: int) -> str:
    return (
        f"average rate: {r['rate_hz']:.3f} Hz | min {r['period_min_s']:.4f} s "
        f"max {r['period_max_s']:.4f} s std dev {r['period_std_s']:.5f} s | window {r['window']} "
        f"| stamp age mean {r['stamp_age_mean_ms']:.2f} ms max {r['stamp_age_max_ms']:.2f} ms "
        f"| bad payloads {dropped}"
    )


def run(args) -> int:
    node = Node("hz", robot=args.robot, router=args.router)
    meter = RateMeter(args.window)

    def on_msg(msg: Message) -> None:
        # the time the sample reached this process, not when the handler ran: the stats query
        # below holds the dispatch thread for a moment, and must not show up as jitter
        meter.add(node.arrival_time, node.arrival_time - msg.stamp)

    sub = node.subscribe(args.topic, type_for(args.topic), on_msg, depth=1000)
    started = time.monotonic()

    def tick() -> None:
        report = meter.report()
        if report is None:
            print(f"no messages on {sub.key} yet", flush=True)
        else:
            line = format_report(report, sub.counters.dropped_decode)
            drops = publisher_drops(node.session, node.robot, args.topic)
            print(line + (f" | publisher {drops}" if drops else ""), flush=True)
        if args.duration and time.monotonic() - started >= args.duration:
            node.stop()

    node.timer(1.0, tick)
    node.spin()
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"topic": args.topic, "report": meter.report(),
                       "bad_payloads": sub.counters.dropped_decode}, f, indent=2)
    return 0
