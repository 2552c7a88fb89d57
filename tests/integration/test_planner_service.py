"""The planner service as a real process on the bus, driving a kinematic base to a goal."""

from __future__ import annotations

import json
import sys
import time

from conftest import wait_until

from dompi.config import load
from dompi.msgs import LocalPlan
from dompi.node import Node


def poses(proc) -> list[dict]:
    return [json.loads(line) for line in proc.stdout().splitlines() if line.startswith("{")]


def watch_status(spawn):
    """A node in the test process that keeps the planner's latest local_plan status."""
    seen = []
    node = Node("watch", load(), robot=spawn.robot, router=spawn.endpoint)
    node.subscribe("local_plan", LocalPlan, lambda m: seen.append(m.status))
    node.start()
    return node, seen




def planner(spawn):
    import subprocess

    from conftest import Proc, bus_env

    argv = [sys.executable, "-m", "services.planner"]
    return Proc(argv, bus_env(spawn.endpoint, spawn.robot), spawn.workdir, "planner")


def test_planner_drives_to_a_goal_and_reports_it(spawn):
    watcher, seen = watch_status(spawn)
    base = spawn("kinematic_base")
    plan = planner(spawn)
    try:
        assert wait_until(lambda: "idle: no goal" in seen, 30), plan.stderr()
        goal = spawn("goal", "2.0", "0.0", cli=True)
        assert goal.popen.wait(20) == 0, goal.stderr()
        assert wait_until(lambda: "goal reached" in seen, 20), (seen[-5:], plan.stderr())
        final = poses(base)[-1]
        assert abs(final["x"] - 2.0) < 0.3 and abs(final["y"]) < 0.3, final
        assert max(p["v"] for p in poses(base)) > 0.5, "the planner never drove"
        time.sleep(0.3)
        assert abs(poses(base)[-1]["v"]) < 1e-6, "after the goal the command is zero"
        assert "goal reached at" in plan.stderr()
        # each change of status is logged once, in the order it happened
        said = [ln.split("INFO status: ", 1)[1] for ln in plan.stderr().splitlines() if "INFO status: " in ln]
        assert said[0] == "idle: no goal" and said[-1] == "goal reached", said
        assert "ok" in said and said.index("ok") < len(said) - 1 and said.count("goal reached") == 1, said
        assert plan.terminate_timed() < 2.0
        assert "Traceback" not in plan.stderr()
    finally:
        plan.close()
        watcher.close()


def test_stale_odometry_gives_a_zero_command_and_the_reason(spawn):
    watcher, seen = watch_status(spawn)
    base = spawn("kinematic_base", "4.0")  # odometry stops after 4 s
    plan = planner(spawn)
    try:
        assert wait_until(lambda: "idle: no goal" in seen, 30), plan.stderr()
        goal = spawn("goal", "20.0", "0.0", cli=True)
        assert goal.popen.wait(20) == 0
        assert wait_until(lambda: any(s.startswith("stale odom") for s in seen), 20), seen[-5:]
        time.sleep(0.3)
        assert abs(poses(base)[-1]["v"]) < 1e-6, "stale odometry must stop the robot"
    finally:
        plan.close()
        watcher.close()


def test_a_goal_in_a_frame_the_planner_does_not_plan_in_is_refused_and_said_so(spawn):
    watcher, seen = watch_status(spawn)
    base = spawn("kinematic_base")
    plan = planner(spawn)
    try:
        assert wait_until(lambda: "idle: no goal" in seen, 30), plan.stderr()
        goal = spawn("goal", "1.0", "0.0", "--frame", "map", cli=True)
        assert goal.popen.wait(20) == 1, goal.stdout()
        err = [ln for ln in goal.stderr().splitlines() if ln.startswith("dompi goal:")]
        assert err == ["dompi goal: refused by the planner: frame 'map' is not supported "
                       "(goals are in odom; there is no map frame yet)"], goal.stderr()
        assert "Traceback" not in goal.stderr()
        assert wait_until(lambda: seen and seen[-1].startswith("goal refused"), 5), seen[-3:]
        time.sleep(0.5)
        assert max(abs(p["v"]) for p in poses(base)) < 1e-6, "a refused goal moves nothing"
        ok = spawn("goal", "1.0", "0.0", cli=True)           # an odom goal after it is taken
        assert ok.popen.wait(20) == 0, ok.stderr()
        assert wait_until(lambda: "goal reached" in seen, 20), (seen[-5:], plan.stderr())
    finally:
        plan.close()
        watcher.close()


def test_hold_without_stops_while_a_named_service_is_gone_and_goes_on_when_it_is_back(spawn):
    """planner.service.hold_without: [idle] — the operator's view, say: while its liveliness token
    is gone the command is zero and the goal is kept; back, the robot drives on to the goal."""
    from conftest import Proc, bus_env

    watcher, seen = watch_status(spawn)
    base = spawn("kinematic_base")
    env = dict(bus_env(spawn.endpoint, spawn.robot), DOMPI__PLANNER__SERVICE__HOLD_WITHOUT="[idle]")
    plan = Proc([sys.executable, "-m", "services.planner"], env, spawn.workdir, "planner")
    console = spawn("idle")
    try:
        assert wait_until(lambda: "idle: no goal" in seen, 30), plan.stderr()
        goal = spawn("goal", "3.0", "0.0", cli=True)
        assert goal.popen.wait(20) == 0, goal.stderr()
        assert wait_until(lambda: poses(base) and poses(base)[-1]["v"] > 0.3, 20), (seen[-3:], plan.stderr())
        console.popen.kill()                                  # the view is gone
        assert wait_until(lambda: seen and seen[-1].startswith("waiting: idle not alive"), 10), seen[-3:]
        time.sleep(0.5)
        x_held = poses(base)[-1]["x"]
        assert abs(poses(base)[-1]["v"]) < 1e-6, "held: the command is zero"
        assert x_held < 2.7, "it reached the goal before the test could hold it"
        back = spawn("idle")
        assert wait_until(lambda: "goal reached" in seen, 30), (seen[-3:], plan.stderr())
        assert "idle is gone: holding" in plan.stderr() and "idle is back" in plan.stderr()
        back.close()
    finally:
        plan.close()
        watcher.close()
