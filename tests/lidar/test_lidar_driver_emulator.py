"""The driver against the emulator, end to end through a real pty and a loopback TCP port:
what comes out is what the emulator was given, to the protocol's precision, in both modes; and
the faults (corrupted bytes, a dropped connection, an unhealthy device) heal."""

from __future__ import annotations

import logging
import threading
import time

import numpy as np
import pytest

from dompi import rplidar as P
from services.lidar.params import LidarParams
from services.lidar.runner import LidarRunner
from sim.devices.rplidar import RplidarEmulator
from conftest import wait_until

log = logging.getLogger("test.lidar")


class Collector:
    def __init__(self):
        self.revs = []
        self.lock = threading.Lock()

    def __call__(self, rev, stamp, scan_time):
        with self.lock:
            self.revs.append((time.monotonic(), rev, scan_time))

    def count(self) -> int:
        with self.lock:
            return len(self.revs)

    def since(self, t: float):
        with self.lock:
            return [r for r in self.revs if r[0] >= t]




@pytest.fixture(params=["tcp", "pty"])
def endpoint(request, tmp_path):
    emu = RplidarEmulator(seed=1)
    url = emu.serve_tcp() if request.param == "tcp" else emu.serve_pty(tmp_path / "rplidar")
    yield emu, url
    emu.close()


def run(url: str, mode: str, **kw):
    col = Collector()
    runner = LidarRunner(LidarParams(scan_mode=mode, retry_s=0.2, **kw), url, col, log, throttle_s=0.0)
    runner.start()
    return runner, col


def matching_given(emu: RplidarEmulator, rev):
    """The revolution the emulator streamed whose sample grid this one is."""
    for g in list(emu.given):
        if len(g.angle_deg) == len(rev.angle_deg) and abs(g.angle_deg[0] - rev.angle_deg[0]) < 1 / 64:
            return g
    return None


@pytest.mark.parametrize("mode", ["express", "standard"])
def test_every_sample_arrives_within_the_protocol_precision(endpoint, mode):
    emu, url = endpoint
    runner, col = run(url, mode)
    try:
        assert wait_until(lambda: col.count() >= 6, 10), runner.counters()
        checked = 0
        for _, rev, scan_time in col.revs[1:6]:
            g = matching_given(emu, rev)
            assert g is not None, "a revolution the emulator never sent"
            da = np.abs((rev.angle_deg - g.angle_deg + 180.0) % 360.0 - 180.0)
            assert da.max() <= 1 / 64                       # q6
            tol_mm = 0.25 if mode == "standard" else 1.0    # q2; express carries whole mm
            assert np.abs(rev.dist_mm - g.dist_mm).max() <= tol_mm / 2 + 1e-9
            assert (rev.dist_mm == 0).sum() == (g.dist_mm == 0).sum()
            assert scan_time == pytest.approx(0.1, abs=0.03)  # real timing: ~10 Hz
            checked += 1
        assert checked == 5
        assert runner.mode == mode
        assert len(col.revs[-1][1].angle_deg) in ((799, 800) if mode == "express" else (199, 200))
    finally:
        runner.stop()


def test_auto_mode_picks_express_on_a_capable_firmware(endpoint):
    _, url = endpoint
    runner, col = run(url, "auto")
    try:
        assert wait_until(lambda: col.count() >= 1, 10)
        assert runner.mode == "express" and runner.info.firmware == (1, 29)
    finally:
        runner.stop()


@pytest.mark.parametrize("mode", ["express", "standard"])
def test_after_a_corrupted_revolution_the_next_is_correct(endpoint, mode):
    emu, url = endpoint
    runner, col = run(url, mode)
    try:
        assert wait_until(lambda: col.count() >= 3, 10)
        emu.inject_corruption(15)
        t = time.monotonic()
        assert wait_until(lambda: len(col.since(t)) >= 3, 3)
        c = runner.counters()
        assert c["damaged_revolutions"] >= 1 and c["resync_bytes"] > 0
        for _, rev, _ in col.since(t)[1:3]:
            g = matching_given(emu, rev)
            assert g is not None
            assert np.abs(rev.dist_mm - g.dist_mm).max() <= 0.5
    finally:
        runner.stop()


def test_a_dropped_connection_resumes_within_two_seconds(endpoint):
    emu, url = endpoint
    runner, col = run(url, "express")
    try:
        assert wait_until(lambda: col.count() >= 3, 10)
        sessions = runner.sessions
        emu.drop_connection(down_s=0.3)
        t = time.monotonic()
        assert wait_until(lambda: runner.sessions > sessions, 3), runner.counters()
        assert wait_until(lambda: len(col.since(t)) >= 1, 2.5)
        first = col.since(t)[0][0] - t
        print(f"dropped connection -> next scan after {first:.2f} s")
        assert first <= 2.0
        assert runner.failures >= 1
    finally:
        runner.stop()


def test_an_error_health_status_is_reported_and_retried(endpoint, caplog):
    emu, url = endpoint
    emu.set_health(P.HEALTH_ERROR, 0x8010, clear_after_resets=2)   # survives the start-up reset
    with caplog.at_level(logging.ERROR, logger="test.lidar"):
        runner, col = run(url, "express")
        try:
            assert wait_until(lambda: col.count() >= 1, 10)
            assert runner.health_errors == 1
            assert "health error (code 0x8010)" in caplog.text
        finally:
            runner.stop()


def test_a_persistent_health_error_keeps_retrying_without_scanning(endpoint):
    emu, url = endpoint
    emu.set_health(P.HEALTH_ERROR, 0x8001, clear_after_resets=0)
    runner, col = run(url, "express", health_retries=2)
    try:
        assert wait_until(lambda: runner.failures >= 2, 10)
        assert col.count() == 0 and runner.health_errors >= 4
        emu.set_health(P.HEALTH_GOOD)                    # the fault clears: scanning starts
        assert wait_until(lambda: col.count() >= 1, 5)
    finally:
        runner.stop()


def test_exit_stops_the_motor_and_the_scan(endpoint):
    emu, url = endpoint
    runner, col = run(url, "express")
    assert wait_until(lambda: col.count() >= 1, 10)
    runner.stop()
    assert wait_until(lambda: emu._pwm == 0 and emu._mode is None, 2)


def test_a_missing_device_is_said_in_a_few_words(tmp_path):
    from services.lidar.driver import LidarError, RplidarDriver

    with pytest.raises(LidarError) as err:
        RplidarDriver(str(tmp_path / "ttyUSB9")).open()
    assert str(err.value) == f"cannot open {tmp_path / 'ttyUSB9'}: no such device (is the lidar plugged in, and the path right?)"
