"""``dompi stats SERVICE``: a running node's counters (drops, handler errors, timer overruns)."""

from __future__ import annotations

import json
import sys

import zenoh

from .. import keys
from . import connect


def query_stats(session: zenoh.Session, robot: str, service: str, timeout_s: float = 2.0):
    """The counters a node reports on ``dompi/<robot>/stats/<service>``, or None if it is silent."""
    for reply in session.get(keys.key(f"stats/{service}", robot), timeout=timeout_s):
        if reply.ok is not None:
            return json.loads(reply.ok.payload.to_bytes())
    return None


def query_all_stats(session: zenoh.Session, robot: str, timeout_s: float = 2.0) -> list[dict]:
    """The counters of every node on ``robot`` that answers within ``timeout_s`` (bad JSON
    skipped); each carries its ``node`` name."""
    out = []
    for reply in session.get(keys.stats_pattern(robot), timeout=timeout_s):
        if reply.ok is None:
            continue
        try:
            data = json.loads(reply.ok.payload.to_bytes())
        except ValueError:
            continue
        data.setdefault("node", keys.topic_of(str(reply.ok.key_expr)).removeprefix("stats/"))
        out.append(data)
    return out


def run(args) -> int:
    node = connect("stats", args, args.timeout)
    if node is None:
        return 2
    with node:
        stats = query_stats(node.session, node.robot, args.service, args.timeout)
    if stats is None:
        print(f"dompi stats: no answer from {args.service} on robot {node.robot}", file=sys.stderr)
        return 1
    print(json.dumps(stats, indent=2))
    return 0
