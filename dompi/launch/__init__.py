"""``dompi up``: the whole stack as separate processes, supervised (children.py), watched on the
bus (monitor.py), assembled for the sim or the robot (stack.py, up.py)."""
