# One image for every Python service (lidar, tracker, planner, base_bridge, sim, viz), and the
# router where eclipse/zenoh cannot be pulled (`dompi router` with the same config file).
# BASE: python:3.11-slim-bookworm where a registry is reachable; elsewhere a base made from
# Debian's packages (scripts/compose-up: debootstrap minbase bookworm + python3, gcc, make).
# WHEELS: where no registry is reachable, scripts/compose-up serves the wheels it made on the
# host from the pinned pyproject.toml on loopback for the build (the build uses the host
# network), so they are read, never copied into a layer; empty: the packages come from PyPI.
ARG BASE=python:3.11-slim-bookworm
FROM ${BASE}
# gcc and make build the firmware core for the simulated chassis; the local base has them
RUN if ! command -v gcc >/dev/null || ! command -v make >/dev/null; then \
        apt-get update && apt-get install -y --no-install-recommends gcc libc6-dev make \
        && rm -rf /var/lib/apt/lists/*; fi

# ---- the pinned packages in a venv, in one layer: the build needs its 1.6 GB once (a stage
# of its own, with the wheelhouse copied in and the venv copied out, took 6.8 GB at its peak)
ARG WHEELS=
# the wheelhouse's pyproject.toml hash: new wheels, a new layer (the URL alone never changes)
ARG WHEELS_STAMP=
COPY pyproject.toml /opt/dompi/pyproject.toml
RUN python3 -m venv /opt/venv && \
    if [ -n "$WHEELS" ]; then \
        /opt/venv/bin/pip install --no-cache-dir --disable-pip-version-check --no-index \
            --find-links "$WHEELS/" -r "$WHEELS/requirements.txt"; \
    else \
        /opt/venv/bin/pip install --no-cache-dir "setuptools>=68" wheel && \
        python3 -c 'import tomllib; print("\n".join(tomllib.load(open("/opt/dompi/pyproject.toml","rb"))["project"]["dependencies"]))' >/tmp/req.txt && \
        /opt/venv/bin/pip install --no-cache-dir -r /tmp/req.txt && rm /tmp/req.txt; \
    fi
ENV PATH=/opt/venv/bin:$PATH PYTHONUNBUFFERED=1

WORKDIR /opt/dompi
COPY pyproject.toml README.md ./
COPY dompi dompi
COPY services services
COPY sim sim
COPY firmware firmware
COPY config config
COPY scripts/docker-entrypoint /usr/local/bin/docker-entrypoint
# editable: config/ and firmware/ are found next to the code, as in a checkout
RUN pip install --no-cache-dir --no-index --no-deps --no-build-isolation -e . \
 && make -C firmware host-lib PYTHON=python \
 && python -c "import sim.devices.firmware_core as f; f.load()"

# `docker stop` sends SIGTERM to PID 1, which is the service itself (exec in the entrypoint)
ENTRYPOINT ["docker-entrypoint"]
CMD ["dompi", "--help"]
