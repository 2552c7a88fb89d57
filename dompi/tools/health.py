"""``dompi health SERVICE``: exit 0 while SERVICE's liveliness token is alive on the bus.

For container healthchecks and scripts: one attempt, no retry loop; exit 1 when the service is not
alive, 2 when the router cannot be reached."""

from __future__ import annotations

import sys

import zenoh

from .. import keys
from ..node import Node, _short


def run(args) -> int:
    node = Node("health", robot=args.robot, router=args.router)
    try:
        session = zenoh.open(node.zenoh_config())
    except zenoh.ZError as exc:
        print(f"dompi health: cannot reach the router at {node.router}: {_short(exc)}", file=sys.stderr)
        return 2
    try:
        key = keys.health_key(args.service, node.robot)
        alive = any(r.ok is not None for r in session.liveliness().get(key, timeout=args.timeout))
    finally:
        session.close()
    if not args.quiet:
        print(f"{args.service}: {'alive' if alive else 'not alive'} on robot {node.robot}")
    return 0 if alive else 1
