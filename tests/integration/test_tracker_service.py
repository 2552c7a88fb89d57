"""The tracker service as a real process: scans and odometry in, tracks out."""

from __future__ import annotations

import sys
import time

from conftest import Proc, bus_env
from dompi.config import load
from dompi.msgs import Tracks
from dompi.node import Node


def test_tracker_service_tracks_a_walking_person(spawn):
    got = []
    node = Node("watch", load(), robot=spawn.robot, router=spawn.endpoint)
    node.subscribe("tracks", Tracks, got.append)
    node.start()
    tracker = Proc([sys.executable, "-m", "services.tracker"],
                   bus_env(spawn.endpoint, spawn.robot), spawn.workdir, "tracker")
    spawn("walker_scans")
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            confirmed = [t for m in got[-3:] for t in m.tracks if t.confirmed]
            if confirmed and abs(confirmed[-1].vy - 1.0) < 0.25:
                break
            time.sleep(0.1)
        confirmed = [t for m in got[-3:] for t in m.tracks if t.confirmed]
        assert confirmed, f"no confirmed track after {len(got)} Tracks messages\\n{tracker.stderr()}"
        t = confirmed[-1]
        assert abs(t.x - 4.0) < 0.2 and abs(t.vy - 1.0) < 0.25, t
        assert got[-1].stamp > 0
        assert tracker.terminate_timed() < 2.0
        assert "Traceback" not in tracker.stderr()
    finally:
        tracker.close()
        node.close()


def warmed_up_tracker(spawn):
    """A watcher keeping every Tracks message, and the tracker service once it has warmed up."""
    got = []
    node = Node("watch", load(), robot=spawn.robot, router=spawn.endpoint)
    node.subscribe("tracks", Tracks, got.append, depth=64)
    node.start()
    tracker = Proc([sys.executable, "-m", "services.tracker"],
                   bus_env(spawn.endpoint, spawn.robot), spawn.workdir, "tracker")
    if not tracker.wait_for("warmed up", 60, stream="stderr"):
        err = tracker.stderr()
        tracker.close()
        node.close()
        raise AssertionError(f"the tracker did not warm up: {err}")
    return node, got, tracker


def test_out_of_order_and_repeated_scans_are_dropped_counted_and_tracking_goes_on(spawn):
    from dompi.tools.stats import query_stats

    node, got, tracker = warmed_up_tracker(spawn)
    try:
        time.sleep(0.3)                                 # it subscribes right after
        scans = spawn("walker_scans", "4")
        deadline = time.monotonic() + 40
        while time.monotonic() < deadline and scans.stdout().count("stale") < 8:
            time.sleep(0.1)
        stale = scans.stdout().count("stale")
        assert stale >= 8, scans.stderr()
        time.sleep(0.3)
        stats = query_stats(node.session, spawn.robot, "tracker") or {}
        assert stale - 2 <= stats.get("tracker", {}).get("old_scans", 0) <= stale + 2, stats
        stamps = [m.stamp for m in got]
        assert stamps == sorted(set(stamps)) and len(stamps) > 10     # every Tracks newer than the last
        assert any(t.confirmed for m in got[-5:] for t in m.tracks), "tracking stopped"
        assert "Traceback" not in tracker.stderr()
    finally:
        tracker.close()
        node.close()


def test_scans_before_the_first_odometry_are_waited_for_quietly_then_tracked(spawn):
    from dompi.tools.stats import query_stats

    node, got, tracker = warmed_up_tracker(spawn)
    try:
        spawn("walker_scans", "0", "2.0")              # the lidar is up 2 s before the base
        deadline = time.monotonic() + 40
        while time.monotonic() < deadline and not any(t.confirmed for m in got[-3:] for t in m.tracks):
            time.sleep(0.1)
        assert any(t.confirmed for m in got[-3:] for t in m.tracks), tracker.stderr()
        stats = query_stats(node.session, spawn.robot, "tracker") or {}
        assert stats.get("tracker", {}).get("unplaced_scans", 0) >= 5, stats   # ~20 in 2 s at 10 Hz
        err = tracker.stderr()
        assert "INFO waiting for odometry: scans are dropped until it comes" in err, err
        assert err.count("waiting for odometry") == 1, err
        assert "WARNING" not in err, err
    finally:
        tracker.close()
        node.close()
