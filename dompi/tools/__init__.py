"""Command-line tools over the bus (``dompi echo``, ``hz``, ``goal``, ``stats``)."""


def connect(tool: str, args, wait_s: float):
    """A node for a command-line tool, connected within ``wait_s``; None (and one line on
    stderr) when no router answers by then."""
    import sys

    from ..node import Node

    import logging
    import os

    node = Node(tool, robot=args.robot, router=args.router)
    if not os.environ.get("DOMPI_LOG"):        # a tool's output is its answer: no "connected…"
        logging.getLogger(tool).setLevel(logging.WARNING)
    if node.open(within_s=wait_s):
        return node
    print(f"dompi {tool}: no zenoh router answers at {node.router} (waited {wait_s:g} s)",
          file=sys.stderr)
    return None

