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
