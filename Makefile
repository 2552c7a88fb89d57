# The two commands of the README. Both set themselves up on a fresh machine:
# the first run creates .venv and installs the pinned dependencies, later runs reuse it.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo test bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)
	bash scripts/install-system-deps --compiler-only
	$(VENV)/bin/dompi up --sim --scenario crossing_walk --until-goal --rerun demo.rrd

test: $(STAMP)
	bash scripts/install-system-deps
	$(PY) -m pytest

bench: $(STAMP)
	$(VENV)/bin/dompi bench bus --json results/bench_bus.json
	$(VENV)/bin/dompi bench lidar --json results/bench_lidar.json
	$(VENV)/bin/dompi bench pipeline --json results/bench_pipeline.json
	$(VENV)/bin/dompi bench safety --json results/bench_safety.json

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis demo.rrd
	$(MAKE) -C firmware clean
