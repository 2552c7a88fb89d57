"""The service's planner in the encounter suite, as the robot runs it: blind people, the tracker
on the simulated scan, the safety layer on, eval seeds.

Two runs per family. Never an active contact, in any run: that is the safety promise (it held
in all 500 eval runs of the last measurement; in the one before, head_on run 39 was an active
contact). Reaching the goal is checked on runs the last
measurement (results/encounters.json, committed with the code) says were reached: a regression
test. The suite itself (dompi bench encounters) is the measure, 50 runs a family, and it
reports the runs that are not reached (passive contacts, stand-offs) rather than hide them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sim.bench.batch import run_batch
from sim.bench.encounters import default_planner
from sim.encounters import EVAL_SEED, key, names

RUNS_PER_FAMILY = 2
# the first test runs the module's batch (~30 episodes, ~1.5 min on 2 idle cores): a machine twice
# as slow, or as loaded, must still finish it
pytestmark = pytest.mark.timeout(600)
MEASURED = Path(__file__).resolve().parents[2] / "results" / "encounters.json"


def reached_runs() -> dict[str, list[int]]:
    """Per family, the first eval runs the committed measurement reached the goal in."""
    doc = json.loads(MEASURED.read_text())
    assert doc["command"]["split"] == "eval" and doc["command"]["tracks"] == "tracker"
    assert doc["command"]["planner"] == default_planner(), "measured with another planner"
    out: dict[str, list[int]] = {}
    for e in sorted(doc["episodes"], key=lambda e: e["run"]):
        if e["success"] and len(out.setdefault(e["scenario"], [])) < RUNS_PER_FAMILY:
            out[e["scenario"]].append(e["run"])
    return out


@pytest.fixture(scope="module")
def episodes():
    runs = reached_runs()
    want = max(max(r) for r in runs.values()) + 1
    # the batch runs 0..want-1 of every family (episode i is the same whatever else runs)
    return runs, run_batch([key(f) for f in names()], [default_planner()], want, EVAL_SEED,
                           workers=2, tracks="tracker", progress=False, safety=True)


@pytest.mark.parametrize("family", names())
def test_the_service_planner_never_drives_into_anyone_and_still_arrives(episodes, family):
    runs, eps = episodes
    mine = [e for e in eps if e.scenario == family]
    for e in mine:
        assert e.outcome != "error", e.error
        assert e.collision_kind != "active", f"{family} run {e.run}: drove into a person"
    assert len(runs[family]) == RUNS_PER_FAMILY
    for e in mine:
        if e.run in runs[family]:
            assert e.success, f"{family} run {e.run}: {e.outcome} ({e.collided_with})"


def test_the_default_planner_is_the_one_the_suite_was_measured_with():
    assert default_planner() == "do_mppi_yield"
