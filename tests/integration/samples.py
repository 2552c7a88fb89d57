"""One fixed, non-trivial sample of every message type, shared by tests and helper processes."""

from __future__ import annotations

import hashlib

import numpy as np

from dompi.msgs import (BaseState, CmdVel, Goal, LocalPlan, Odometry, Path, Safety, Scan,
                        SimTruth, Track, Tracks)

STAMP = 1_765_000_000.25


def samples() -> dict[str, object]:
    rng = np.random.default_rng(7)
    ranges = rng.uniform(0.15, 12.0, 800).astype(np.float32)
    ranges[::50] = np.inf
    return {
        "scan": Scan(stamp=STAMP, ranges=ranges, intensities=rng.uniform(0, 63, 800).astype(np.float32)),
        "tracks": Tracks(stamp=STAMP, tracks=[
            Track(id=i, x=1.0 + i, y=-2.0, vx=1.2, vy=0.1 * i, radius=0.3, radius_var=0.01,
                  covariance=np.diag([0.1, 0.1, 0.2, 0.2]), age=1.5, hits=12, confirmed=True)
            for i in range(3)
        ]),
        "odom": Odometry(stamp=STAMP, x=1.5, y=-0.5, theta=0.3, v=0.7, w=-0.2),
        "base/state": BaseState(stamp=STAMP, control_mode="can", estop=False, fault_bits=5,
                                battery_v=24.3, can_link="ok", rx_errors=1, tx_errors=0),
        "goal": Goal(stamp=STAMP, x=10.0, y=0.0, theta=None, tolerance=0.25),
        "plan": Path(stamp=STAMP, poses=np.column_stack([np.linspace(0, 10, 100),
                                                         np.zeros(100), np.zeros(100)])),
        "local_plan": LocalPlan(stamp=STAMP, trajectory=rng.normal(size=(30, 3)).astype(np.float32),
                                samples=rng.normal(size=(5, 30, 3)).astype(np.float32),
                                sample_costs=rng.uniform(0, 100, 5).astype(np.float32),
                                predictions=rng.normal(size=(2, 30, 2)).astype(np.float32),
                                status="ok", cycle_ms=2.1),
        "cmd_vel": CmdVel(stamp=STAMP, v=0.5, w=0.1),
        "safety": Safety(stamp=STAMP, action="approach", reason="return 0.62 m away in the protective field",
                         v_requested=0.8, w_requested=0.1, v=0.45, w=0.056, scan_age=0.04,
                         field=np.array([[0.4, 0.35], [-0.4, 0.35], [-0.4, -0.35], [0.9, -0.35],
                                         [0.4, 0.35]], np.float32),
                         triggers=np.array([[0.95, 0.1]], np.float32)),
        "sim/truth": SimTruth(stamp=STAMP, sim_time=12.5, x=1.0, y=2.0, theta=0.1, v=0.5,
                              pedestrians=np.array([[3.0, 1.0, -1.2, 0.0, 0.3]]),
                              pedestrian_ids=np.array([4]), collision=False),
    }


def digest(msg) -> str:
    """A fingerprint of a message's content, ignoring the seq the publishing node assigns."""
    seq, msg.seq = msg.seq, 0
    try:
        return hashlib.sha256(msg.encode()).hexdigest()[:16]
    finally:
        msg.seq = seq
