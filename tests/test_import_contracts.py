"""Imports point one way (.importlinter): the runtime library imports no service and no
simulator, no service imports another, services import nothing of the simulator, and the
simulator proper imports no service. Checked with import-linter's own command."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_import_contracts_hold():
    exe = shutil.which("lint-imports") or str(Path(sys.executable).parent / "lint-imports")
    r = subprocess.run([exe, "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    summary = re.search(r"Contracts: (\d+) kept, (\d+) broken", r.stdout)
    assert summary, r.stdout[-3000:] + r.stderr[-3000:]
    assert r.returncode == 0 and int(summary.group(2)) == 0, r.stdout[-5000:]
    assert int(summary.group(1)) == 4


def test_a_new_upward_import_breaks_a_contract(tmp_path):
    """The contract can fail: a copy of the tree where dompi imports a service is refused."""
    for name in ("dompi", "services", "sim"):
        shutil.copytree(ROOT / name, tmp_path / name, ignore=shutil.ignore_patterns("__pycache__", "build"))
    shutil.copy(ROOT / ".importlinter", tmp_path / ".importlinter")
    (tmp_path / "dompi" / "upward.py").write_text("from services.planner import params  # noqa\n")
    exe = shutil.which("lint-imports") or str(Path(sys.executable).parent / "lint-imports")
    r = subprocess.run([exe, "--no-cache"], cwd=tmp_path, capture_output=True, text=True, timeout=300,
                       env={"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin"})
    assert r.returncode != 0 and "dompi.upward -> services.planner" in r.stdout, r.stdout[-3000:]
