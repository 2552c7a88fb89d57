"""``dompi goal X Y [THETA]``: send a navigation goal to the robot's planner."""

from __future__ import annotations

import sys
import time

from ..msgs import Goal, LocalPlan
from ..planning import Status
from . import connect


def run(args) -> int:
    goal = Goal(x=args.x, y=args.y, theta=args.theta, tolerance=args.tolerance,
                frame_id=args.frame)
    goal.encode()  # check the values before touching the network
    node = connect("goal", args, args.wait)
    if node is None:
        return 2
    with node:
        pub = node.publisher("goal")
        deadline = time.monotonic() + args.wait
        while not pub.matching_status.matching and time.monotonic() < deadline:
            time.sleep(0.02)
        if not pub.matching_status.matching:
            print(f"dompi goal: nobody subscribes to {pub.key_expr} after {args.wait:g} s "
                  f"(is the planner running on robot {node.robot}?)", file=sys.stderr)
            return 1
        replies: list[LocalPlan] = []
        node.subscribe("local_plan", LocalPlan, replies.append, depth=8)
        goal.stamp = time.time()     # the planner echoes it in local_plan.goal_stamp
        node.publish("goal", goal)
        deadline = time.monotonic() + args.wait
        # the first status that names this goal says whether the planner took it (a refusal, why)
        while time.monotonic() < deadline and not any(r.goal_stamp == goal.stamp for r in replies):
            node.dispatch_once(0.02)
        answer = next((r.status for r in replies if r.goal_stamp == goal.stamp), None)
        if answer is None:
            print(f"dompi goal: sent, but the planner on robot {node.robot} did not say it took "
                  f"the goal within {args.wait:g} s", file=sys.stderr)
            return 1
        if Status.of(answer) is Status.GOAL_REFUSED:
            print(f"dompi goal: refused by the planner: {answer.removeprefix('goal refused: ')}",
                  file=sys.stderr)
            return 1
    heading = "any heading" if args.theta is None else f"theta {args.theta:g} rad"
    print(f"goal sent to {node.robot}: x {args.x:g} m, y {args.y:g} m, {heading}, "
          f"tolerance {args.tolerance:g} m")
    return 0
