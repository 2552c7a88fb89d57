"""The baselines: they reach the goal on the scenario they were tuned on; MPC survives a solver
that fails."""

from __future__ import annotations

import numpy as np
import pytest

from dompi.msgs import Goal
from dompi.planning import Footprint, Observation
from services.planner.baselines.dwa import DWA
from services.planner.baselines.mpc import MPC
from sim import scenario
from sim.bench.episode import run_episode, stream
from sim.bench.registry import TruthTracks


@pytest.mark.parametrize("planner", [DWA, MPC])
def test_baseline_reaches_the_goal_on_static(planner):
    ep = scenario.load("static").episode(0, stream(0, 0, "scenario"))
    r = run_episode(ep, planner(), TruthTracks(), 0, 0)
    assert r.success, r.outcome
    assert r.min_static_clearance_m > 0.05


def test_dwa_stops_rather_than_drive_into_a_wall():
    from dompi.msgs import Scan

    ranges = np.full(720, np.inf, np.float32)
    ranges[330:390] = 0.45  # a wall just ahead, across the whole front
    scan = Scan(stamp=1.0, angle_min=-np.pi, angle_increment=2 * np.pi / 720, ranges=ranges)
    dwa = DWA()
    dwa.reset(np.random.default_rng(0))
    obs = Observation(t=1.0, pose=np.zeros(3), velocity=np.array([0.5, 0.0]), goal=Goal(x=5.0, y=0.0),
                      path=np.zeros((0, 3)), footprint=Footprint(), scan=scan, scan_pose=np.zeros(3))
    cmd = dwa.plan(obs)
    assert cmd.v < 0.5, "it must not keep driving at the wall"


def test_mpc_holds_its_last_plan_then_stops_when_the_solver_fails(monkeypatch):
    mpc = MPC()
    mpc.reset(np.random.default_rng(0))
    obs = lambda t: Observation(t=t, pose=np.array([0.1 * t, 0.0, 0.0]),  # noqa: E731
                                velocity=np.array([0.5, 0.0]), goal=Goal(x=10.0, y=0.0),
                                path=np.column_stack([np.linspace(0, 10, 201), np.zeros(201), np.zeros(201)]),
                                footprint=Footprint())
    first = mpc.plan(obs(0.0))
    assert first.info["status"] == "ok" and first.v > 0
    def fail():
        raise RuntimeError("Infeasible_Problem_Detected")
    monkeypatch.setattr(mpc.opti, "solve", fail)
    held = [mpc.plan(obs(0.1 * k)) for k in range(1, 4)]
    assert all(c.info["status"] == "holding the last feasible plan" for c in held)
    assert all(c.v > 0 for c in held), "the last feasible plan is still followed"
    for k in range(4, 12):
        last = mpc.plan(obs(0.1 * k))
    assert (last.v, last.w) == (0.0, 0.0) and "solver failed" in last.info["status"]
    assert mpc.failures >= 6
