# One image for every Python service (lidar, tracker, planner, base_bridge, sim, viz), and the
# router where eclipse/zenoh cannot be pulled (`dompi router` with the same config file).
# BASE: python:3.11-slim-bookworm where a registry is reachable; elsewhere a base made from
# Debian's packages (scripts/compose-up: debootstrap minbase bookworm + python3, gcc, make).
# wheelhouse/: wheels made on the host from the pinned pyproject.toml (scripts/compose-up); when
# it holds a requirements.txt the image is built without the network, else from PyPI.
ARG BASE=python:3.11-slim-bookworm

# ---- the pinned packages in a venv; the wheelhouse stays in this stage, not in the image
FROM ${BASE} AS packages
RUN python3 -m venv /opt/venv
ENV PATH=/opt/venv/bin:$PATH
COPY wheelhouse /wheelhouse
COPY pyproject.toml /opt/dompi/pyproject.toml
RUN if [ -f /wheelhouse/requirements.txt ]; then \
        pip install --no-cache-dir --no-index --find-links /wheelhouse -r /wheelhouse/requirements.txt; \
    else \
        pip install --no-cache-dir "setuptools>=68" wheel && \
        python3 -c 'import tomllib; print("\n".join(tomllib.load(open("/opt/dompi/pyproject.toml","rb"))["project"]["dependencies"]))' >/tmp/req.txt && \
        pip install --no-cache-dir -r /tmp/req.txt; \
    fi

# ---- the image: the base, the venv, the code
FROM ${BASE}
# gcc and make build the firmware core for the simulated chassis; the local base has them
RUN if ! command -v gcc >/dev/null || ! command -v make >/dev/null; then \
        apt-get update && apt-get install -y --no-install-recommends gcc libc6-dev make \
        && rm -rf /var/lib/apt/lists/*; fi
COPY --from=packages /opt/venv /opt/venv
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
