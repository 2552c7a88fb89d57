"""Static structure is never a moving person in the live stack: the real-time sim (its RPLIDAR
emulator measures beam by beam on the wall clock while the chassis moves), the lidar, tracker
and base-bridge services as processes, and a driver weaving past walls, boxes and pillars at
0.8 m/s and ±1.5 rad/s. The lockstep twin is tests/tracker/test_static_while_driving.py."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import Proc, bus_env, start_bridge, wait_until
from dompi.config import load
from dompi.msgs import SimTruth, Tracks
from dompi.node import Node
from dompi.router import free_port

SLALOM = Path(__file__).parents[1] / "data" / "slalom.yaml"
DRIVE_S = 10.0

pytestmark = pytest.mark.timeout(240)


def test_no_confirmed_moving_track_on_static_structure_while_driving_and_turning(spawn):
    chassis_port, lidar_port = free_port(), free_port()
    env = bus_env(spawn.endpoint, spawn.robot)
    sim = Proc([sys.executable, "-m", "sim", "--scenario", str(SLALOM)],
               dict(env, DOMPI__SIM__SERVICE__CHASSIS=f"tcp:127.0.0.1:{chassis_port}",
                    DOMPI__SIM__SERVICE__LIDAR=f"tcp:127.0.0.1:{lidar_port}"), spawn.workdir, "sim")
    procs = [sim]
    tracks: list[Tracks] = []
    truth: list[SimTruth] = []
    node = Node("watch", load(), robot=spawn.robot, router=spawn.endpoint)
    node.subscribe("tracks", Tracks, tracks.append, depth=256)
    node.subscribe("sim/truth", SimTruth, truth.append, depth=256)
    node.start()
    try:
        assert sim.wait_for("RPLIDAR on", 60, stream="stderr"), sim.stderr()
        procs.append(Proc([sys.executable, "-m", "services.lidar"],
                          dict(env, LIDAR_PORT=f"socket://127.0.0.1:{lidar_port}"), spawn.workdir, "lidar"))
        tracker = Proc([sys.executable, "-m", "services.tracker"], env, spawn.workdir, "tracker")
        procs.append(tracker)
        procs.append(start_bridge(spawn, f"socket://127.0.0.1:{chassis_port}"))
        assert tracker.wait_for("warmed up", 90, stream="stderr"), tracker.stderr()
        assert wait_until(lambda: len(tracks) > 10 and len(truth) > 10, 60), \
            f"{len(tracks)} tracks, {len(truth)} truth messages\n{tracker.stderr()[-2000:]}"
        driver = spawn("slalom_driver", str(DRIVE_S))
        procs.append(driver)
        assert driver.wait_for("driving", 30), driver.stderr()
        start = len(tracks)
        t_start = time.time()
        assert driver.wait_for("stopped", DRIVE_S + 60), driver.stderr()
        during = [m for m in tracks[start:] if m.stamp >= t_start]
        moved = [m for m in truth if m.stamp >= t_start]
        # the drive happened as meant: far, fast and turning hard
        xy = np.array([(m.x, m.y) for m in moved])
        assert np.hypot(*(xy[-1] - xy[0])) > 5.0, xy[[0, -1]]
        assert max(m.v for m in moved) > 0.7
        assert max(abs(m.w) for m in moved) > 1.3
        assert not any(m.collision for m in moved)
        assert len(during) >= 0.8 * DRIVE_S * 10          # a Tracks message per scan, 10 Hz
        phantoms = {t.id: (round(t.x, 2), round(t.y, 2), round(math.hypot(t.vx, t.vy), 2))
                    for m in during for t in m.tracks
                    if t.confirmed and math.hypot(t.vx, t.vy) > 0.2}
        # Without de-skew and the free-space test there are dozens a drive. With them, walls
        # still walked in 3 of 18 drives measured (2 of 12 beside a busy process): the emulator
        # cast beams it sent late from where the robot was when it sent them, and the tracker
        # placed scans with a pose guessed ahead of the odometry. With beams cast at their own
        # time and scans waiting for their odometry: 1 drive of 28 (16 of them beside a busy
        # process), one wall piece placed 0.1-0.2 m off by the odometry's heading; with the yaw
        # filter no longer learning the encoders' lag as gyro bias, still 1 of 12, at the same
        # place (the south wall past the box's shadow). With the free-space test's angle grown
        # with the turn rate (a scan's heading is off by turn rate times the clocks' error): none
        # in 70 drives, 12 of them beside two lockstep benches that kept both cores busy. None.
        assert not phantoms, f"confirmed moving tracks on static structure: {phantoms}"
        print(f"confirmed movers on structure this drive: {phantoms}")
    finally:
        node.close()
        for p in reversed(procs):
            p.close()
