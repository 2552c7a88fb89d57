"""``dompi nodes`` and ``dompi topics``: what runs on the bus, like ``ros2 node list`` and
``ros2 topic list -v``.

Nodes are the liveliness tokens alive on ``dompi/<robot>/health/*``; what each publishes and
subscribes to comes from its stats (``dompi/<robot>/stats/*``). Topics are what arrives on
``dompi/<robot>/**`` during ``--duration``, with the message type, the rate, and the nodes whose
stats name the topic; a topic a node declared but nobody sent on in the window shows rate 0."""

from __future__ import annotations

import sys
import time

from .. import keys
from ..msgs import DecodeError, decode_any
from . import connect
from .stats import query_all_stats
from .topics import TOPIC_TYPES


def _alive(session, robot: str, timeout_s: float) -> list[str]:
    pattern = keys.health_pattern(robot)
    names = {keys.topic_of(str(r.ok.key_expr)).removeprefix("health/")
             for r in session.liveliness().get(pattern, timeout=timeout_s) if r.ok is not None}
    return sorted(names)


def _stats(session, robot: str, timeout_s: float) -> dict[str, dict]:
    return {data["node"]: data for data in query_all_stats(session, robot, timeout_s)}


def _table(rows: list[list[str]], head: list[str]) -> str:
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
    fmt = lambda r: "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip()   # noqa: E731
    return "\n".join([fmt(head), *map(fmt, rows)])


def nodes(args) -> int:
    node = connect("nodes", args, args.wait)
    if node is None:
        return 2
    with node:
        alive = _alive(node.session, node.robot, args.wait)
        stats = _stats(node.session, node.robot, args.wait)
    alive = [n for n in alive if n != "nodes"]
    if not alive:
        print(f"dompi nodes: no node alive on robot {node.robot}", file=sys.stderr)
        return 1
    rows = []
    for name in alive:
        s = stats.get(name, {})
        pubs = ", ".join(sorted(s.get("published", {}))) or "-"
        subs = ", ".join(sorted(s.get("subscriptions", {}))) or "-"
        rows.append([name, pubs, subs])
    print(_table(rows, ["NODE", "PUBLISHES", "SUBSCRIBES"]))
    return 0


def topics(args) -> int:
    node = connect("topics", args, args.wait)
    if node is None:
        return 2
    seen: dict[str, list] = {}            # topic -> [count, type name]
    with node:
        sub = node.session.declare_subscriber(keys.every_topic(node.robot))
        try:
            end = time.monotonic() + args.duration
            while time.monotonic() < end:
                sample = sub.try_recv()
                if sample is None:
                    time.sleep(0.005)
                    continue
                topic = keys.topic_of(str(sample.key_expr))
                entry = seen.setdefault(topic, [0, ""])
                entry[0] += 1
                if not entry[1]:
                    declared = TOPIC_TYPES.get(topic)
                    if declared is not None:
                        entry[1] = declared.__name__
                    else:
                        try:
                            entry[1] = type(decode_any(sample.payload.to_bytes())).__name__
                        except DecodeError:
                            entry[1] = "(not a dompi message)"
        finally:
            sub.undeclare()
        stats = _stats(node.session, node.robot, args.wait)
    pubs: dict[str, set] = {}
    subs: dict[str, set] = {}
    for name, s in stats.items():
        for t in s.get("published", {}):
            pubs.setdefault(t, set()).add(name)
        for t in s.get("subscriptions", {}):
            subs.setdefault(t, set()).add(name)
    names = sorted(set(seen) | set(pubs))
    if not names:
        print(f"dompi topics: nothing published on robot {node.robot} in {args.duration:g} s",
              file=sys.stderr)
        return 1
    rows = []
    for t in names:
        count, tname = seen.get(t, [0, ""])
        tname = tname or (TOPIC_TYPES[t].__name__ if t in TOPIC_TYPES else "?")
        rows.append([t, tname, f"{count / args.duration:.1f}",
                     ", ".join(sorted(pubs.get(t, ()))) or "-", ", ".join(sorted(subs.get(t, ()))) or "-"])
    print(_table(rows, ["TOPIC", "TYPE", "RATE HZ", "PUBLISHERS", "SUBSCRIBERS"]))
    return 0
