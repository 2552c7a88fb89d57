"""docker-compose.yml: valid for docker-compose (v1, the Debian package) and shaped as the
deployment needs: the router at our zenoh version, profiles for sim and hardware, restart
policies, and liveliness healthchecks through `dompi health`."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]


def compose() -> dict:
    return yaml.safe_load((ROOT / "docker-compose.yml").read_text())


def test_docker_compose_validates_the_file():
    exe = shutil.which("docker-compose")
    assert exe, "docker-compose missing: run scripts/install-system-deps"
    for profile in ([], ["--profile", "sim"], ["--profile", "hardware"]):
        r = subprocess.run([exe, "-f", str(ROOT / "docker-compose.yml"), *profile, "config", "-q"],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr


def test_router_image_matches_the_pinned_zenoh():
    pinned = re.search(r'"eclipse-zenoh==(\d+\.\d+)\.\d+"', (ROOT / "pyproject.toml").read_text()).group(1)
    image = compose()["services"]["router"]["image"]       # ${DOMPI_ROUTER_IMAGE:-eclipse/zenoh:X}
    default = re.fullmatch(r"\$\{DOMPI_ROUTER_IMAGE:-(.+)\}", image).group(1)
    assert default.startswith(f"eclipse/zenoh:{pinned}.")
    assert "/etc/zenoh/router.json5" in " ".join(compose()["services"]["router"]["command"])


def test_profiles_restarts_and_healthchecks():
    services = compose()["services"]
    assert services["sim"]["profiles"] == ["sim"]
    assert services["lidar-hw"]["profiles"] == ["hardware"]
    # /dev and a cgroup rule for USB serial adapters, so a missing lidar is waited for
    assert "/dev:/dev" in services["lidar-hw"]["volumes"]
    assert "c 188:* rmw" in services["lidar-hw"]["device_cgroup_rules"]
    assert services["base_bridge-hw"]["network_mode"] == "host"
    # the robot's SocketCAN unless the site names another (the services' own variable)
    assert services["base_bridge-hw"]["environment"]["CAN_INTERFACE"] == "${CAN_INTERFACE:-socketcan}"
    assert services["base_bridge"]["environment"]["CAN_INTERFACE"] == "slcan"
    for name, svc in services.items():
        assert svc.get("restart") == "always", name            # a crash or a docker kill: again
        if name == "router":
            continue
        assert svc["build"]["context"] == "." and "dompi" in svc["image"]
        assert svc["build"]["args"]["BASE"].endswith(":-python:3.11-slim-bookworm}")
        test = svc["healthcheck"]["test"]
        assert test[:3] == ["CMD", "dompi", "health"] and test[3] == name.removesuffix("-hw")
