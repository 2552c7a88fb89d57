"""`dompi demo` (the bus and the planner on their own; `make demo` runs `dompi up --sim`) leaves a
valid Rerun recording of what it measured."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path


def test_demo_prints_a_result_and_leaves_a_recording(tmp_path):
    rrd = tmp_path / "demo.rrd"
    proc = subprocess.run([sys.executable, "-m", "dompi", "demo", "--count", "100",
                           "--rerun", str(rrd)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "bus: every message arrived" in proc.stdout
    assert "crossing_walk with do_mppi: success" in proc.stdout
    assert "result: the bus delivered everything and the robot reached B safely" in proc.stdout
    rerun = shutil.which("rerun") or str(Path(sys.executable).parent / "rerun")
    verify = subprocess.run([rerun, "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    listing = subprocess.run([rerun, "rrd", "print", str(rrd)], capture_output=True, text=True)
    for entity in ("/bus/scan/latency_ms", "/bus/cmd_vel/latency_ms", "/bus/summary",
                   "/sim/world/robot", "/sim/world/people", "/sim/world/static", "/sim/scan",
                   "/sim/tracks", "/sim/plan/chosen", "/sim/plan/samples", "/sim/plan/predictions",
                   "/sim/plan/reference", "/sim/plots/cmd_v", "/sim/plots/nearest_person_gap_m"):
        assert f" - {entity} " in listing.stdout, f"{entity} missing from the recording"
    assert "with 100 rows" in listing.stdout, "one latency sample per timed message"
