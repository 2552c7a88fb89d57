"""The service's planner in the encounter suite: the first eval runs of every family, blind
people, the tracker on the simulated scan, the safety layer on, as the robot runs. No active
contact and the goal reached; the suite (dompi bench encounters) measures 50 runs each."""

from __future__ import annotations

import pytest

from sim.bench.batch import run_batch
from sim.bench.encounters import default_planner
from sim.encounters import EVAL_SEED, key, names

RUNS = 2


@pytest.fixture(scope="module")
def episodes():
    return run_batch([key(f) for f in names()], [default_planner()], RUNS, EVAL_SEED, workers=2,
                     tracks="tracker", progress=False, safety=True)


@pytest.mark.parametrize("family", names())
def test_the_service_planner_yields_and_arrives(episodes, family):
    runs = [e for e in episodes if e["scenario"] == family]
    assert len(runs) == RUNS
    for e in runs:
        assert e["outcome"] != "error", e.get("error")
        assert e["collision_kind"] != "active", f"{family} run {e['run']}: drove into a person"
        assert e["success"], f"{family} run {e['run']}: {e['outcome']} ({e['collided_with']})"


def test_the_default_planner_is_the_one_the_suite_was_measured_with():
    assert default_planner() == "do_mppi_yield"
