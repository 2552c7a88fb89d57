# One image for every Python service (lidar, tracker, planner, base_bridge, sim, viz).
# The firmware core is compiled into the image for the simulated chassis.
FROM python:3.11-slim-bookworm

RUN apt-get update \
 && apt-get install -y --no-install-recommends gcc libc6-dev make \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /opt/dompi
COPY pyproject.toml README.md ./
COPY dompi dompi
COPY services services
COPY sim sim
COPY firmware firmware
COPY config config
# editable: config/ and firmware/ are found next to the code, as in a checkout
RUN pip install --no-cache-dir -e . \
 && make -C firmware host-lib PYTHON=python \
 && python -c "import sim.devices.firmware_core as f; f.load()"

ENV PYTHONUNBUFFERED=1
CMD ["dompi", "--help"]
