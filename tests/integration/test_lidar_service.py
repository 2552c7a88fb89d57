"""The lidar service as a real process reading the RPLIDAR emulator (its own process) through a
pty: robot-frame scans at 10 Hz on the bus, counters in `dompi hz scan`, and a replugged device
picked up again without restarting the service."""

from __future__ import annotations

import json
import math
import sys
import time

import numpy as np
from conftest import Proc, bus_env, wait_until

from dompi.config import load
from dompi.msgs import Scan
from dompi.node import Node




def emulator(spawn, link, name="emulator") -> Proc:
    return Proc([sys.executable, "-m", "sim.devices.rplidar", "--pty", str(link)],
                bus_env(spawn.endpoint, spawn.robot), spawn.workdir, name)


def lidar_service(spawn, link) -> Proc:
    env = bus_env(spawn.endpoint, spawn.robot)
    env.update(LIDAR_PORT=str(link), DOMPI__LIDAR__RETRY_S="0.3", DOMPI__NODE__LOG_THROTTLE_S="0.5")
    return Proc([sys.executable, "-m", "services.lidar"], env, spawn.workdir, "lidar")


def range_at(scan: Scan, bearing: float) -> float:
    i = int(round((bearing - scan.angle_min) / scan.angle_increment)) % len(scan.ranges)
    return float(scan.ranges[i])


def sector_min(scan: Scan, lo: float, hi: float) -> float:
    b = scan.angle_min + scan.angle_increment * np.arange(len(scan.ranges))
    return float(scan.ranges[(b > lo) & (b < hi)].min())


def test_scans_in_the_robot_frame_at_ten_hertz_and_a_replug_recovers(spawn, tmp_path):
    link = tmp_path / "rplidar"
    emu = emulator(spawn, link)
    assert emu.wait_for("emulator on", 20, stream="stderr"), emu.stderr()
    svc = lidar_service(spawn, link)
    scans: list[tuple[float, Scan]] = []
    watch = Node("watch", load(), robot=spawn.robot, router=spawn.endpoint)
    watch.subscribe("scan", Scan, lambda s: scans.append((time.monotonic(), s)), depth=64)
    watch.start()
    try:
        assert wait_until(lambda: len(scans) >= 15, 30), svc.stderr()
        s = scans[-1][1]
        assert s.frame_id == "base_link" and len(s.ranges) == 800
        # the fixed room: walls 5 m ahead and 4 m to either side, the shelf ahead-left
        assert abs(range_at(s, 0.0) - 5.0) < 0.01
        assert abs(range_at(s, math.pi / 2) - 4.0) < 0.01 and abs(range_at(s, -math.pi / 2) - 4.0) < 0.01
        assert sector_min(s, 0.3, 0.8) < 2.6 and sector_min(s, -0.8, -0.3) > 4.0
        periods = np.diff([t for t, _ in scans[-11:]])
        assert 0.08 < periods.mean() < 0.12
        assert all(0.0 < time.time() - m.stamp < 0.5 for _, m in scans[-3:])

        hz = spawn("hz", "scan", "--duration", "3", "--json", str(tmp_path / "hz.json"), cli=True)
        assert hz.popen.wait(30) == 0, hz.stderr()
        report = json.loads((tmp_path / "hz.json").read_text())["report"]
        assert 9.0 < report["rate_hz"] < 11.0
        assert "publisher lidar:" in hz.stdout() and "damaged_revolutions 0" in hz.stdout()

        emu.close()                                   # unplugged: the pty and its path vanish
        time.sleep(1.0)
        n = len(scans)
        emu2 = emulator(spawn, link, "emulator2")     # plugged back in
        assert emu2.wait_for("emulator on", 20, stream="stderr")
        t_plug = time.monotonic()
        assert wait_until(lambda: len(scans) > n + 5, 15), svc.stderr()
        print(f"replug -> first scan after {scans[n][0] - t_plug:.2f} s")
        err = svc.stderr()
        assert "Traceback" not in err and "retrying" in err
        emu2.close()
    finally:
        watch.close()
        svc.close()
        emu.close()
