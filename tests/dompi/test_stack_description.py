"""The process graph is written once (config/stack.yaml): the compose file, the README's and the
design document's tables and the import contracts must say what it says."""

from __future__ import annotations

import configparser
import re
from pathlib import Path

import pytest
import yaml

from dompi import access, stack
from dompi.errors import UserError

ROOT = Path(__file__).resolve().parents[2]
SPEC = stack.load()
# what compose fills the description's placeholders with
COMPOSE_VALUES = {"chassis_port": 5760, "lidar_port": 5761, "state_dir": "/var/lib/dompi"}
COMMON_ENV = {"DOMPI_ROUTER", "DOMPI_ROBOT", "DOMPI_CERTS"}       # x-python-service, every container
# compose's counterpart of `dompi up --scenario`: a choice of the run, not of the graph
COMPOSE_CHOICES = {"sim": {"DOMPI__SIM__SERVICE__SCENARIO"}}


def _compose() -> dict:
    return yaml.safe_load((ROOT / "docker-compose.yml").read_text())["services"]


def _param(dotted: str):
    value = yaml.safe_load((ROOT / "config" / "params.yaml").read_text())
    for part in dotted.split("."):
        value = value[part]
    return value


def _container(compose: dict, service: stack.ServiceSpec, profile: str) -> tuple[str, dict]:
    found = [(name, c) for name, c in compose.items()
             if c.get("command") == ["python", "-m", service.module]
             and profile in c.get("profiles", stack.PROFILES)]
    assert len(found) == 1, f"{service.name} in the {profile} profile: {[n for n, _ in found]}"
    return found[0]


@pytest.mark.parametrize("profile", stack.PROFILES)
def test_compose_runs_the_described_services_with_the_described_environment(profile):
    compose = _compose()
    described = SPEC.in_profile(profile)
    for service in described:
        name, container = _container(compose, service, profile)
        env = {k: str(v) for k, v in container["environment"].items()
               if k not in COMMON_ENV | COMPOSE_CHOICES.get(service.name, set())}
        want = service.environment(profile, **COMPOSE_VALUES)
        if profile == "hardware":        # the device variables, passed through with params' default
            want |= {var: f"${{{var}:-{_param(key)}}}" for var, key in service.devices.items()}
        assert env == want, f"docker-compose.yml {name}"
    running = {n for n, c in compose.items() if n != "router" and profile in c.get("profiles", stack.PROFILES)}
    assert running == {_container(compose, s, profile)[0] for s in described}, \
        "compose runs a service the description does not have"


def test_the_description_names_each_device_by_a_parameter_that_exists():
    for service in SPEC.services.values():
        for var, key in service.devices.items():
            assert isinstance(_param(key), str), (service.name, var, key)


def _table(text: str, header: str) -> dict[str, list[str]]:
    """The rows of the markdown table whose header line starts with ``header``: first cell ->
    the other cells."""
    lines = text.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith(header))
    rows = {}
    for ln in lines[start + 2:]:
        if not ln.startswith("|"):
            break
        cells = [c.strip() for c in ln.strip().strip("|").split("|")]
        rows[cells[0].strip("`")] = cells[1:]
    return rows


def _names(cell: str) -> set[str]:
    """The names in a cell: each `quoted` one whole, and the bare words."""
    quoted = re.findall(r"`([^`]+)`", cell)
    return set(quoted) | set(re.findall(r"[\w/]+", re.sub(r"`[^`]+`", " ", cell)))


def test_the_readmes_access_table_is_the_descriptions():
    rows = _table((ROOT / "README.md").read_text(), "| subject | puts | subscribes to |")
    for service in SPEC.services.values():
        if service.site_wide:
            continue
        puts, subscribes = rows[f"{service.name}.<r>"][:2]
        assert _names(puts) == set(service.puts), service.name
        assert (_names(subscribes) if service.subscribes else set()) == set(service.subscribes), service.name


@pytest.mark.parametrize("document, header", [("README.md", "| topic | type"),
                                              ("docs/architecture.md", "| topic | type")])
def test_the_topic_tables_name_the_described_publishers_and_subscribers(document, header):
    rows = _table((ROOT / document).read_text(), header)
    for service in SPEC.services.values():
        for topic in service.puts:
            assert service.name in _names(rows[topic][1]), f"{document}: {topic} is put by {service.name}"
    if len(next(iter(rows.values()))) < 3:
        return                                          # a table without a subscribers column
    processes = set(SPEC.services) - {"viz"}            # viz takes everything
    for topic, cells in rows.items():
        said = _names(cells[2]) & processes
        subscribed = {s.name for s in SPEC.services.values() if topic in s.subscribes}
        assert said == subscribed, f"{document}: {topic}'s subscribers"


def test_the_independence_contract_lists_every_service():
    ini = configparser.ConfigParser()
    ini.read(ROOT / ".importlinter")
    listed = set(ini["importlinter:contract:services-independent"]["modules"].split())
    assert listed == {s.module for s in SPEC.services.values() if s.module.startswith("services.")}


def test_the_access_rules_grant_what_the_description_says():
    for service in SPEC.services.values():
        role = access.ROLES[service.name]
        assert (role.puts, role.subscribes, role.watches) == (service.puts, service.subscribes, service.watches)
    assert set(access.ROLES) == set(SPEC.services) | {"operator"}


@pytest.mark.parametrize("mutate, says", [
    (lambda d: d["services"]["lidar"].update(modul="x"), "services.lidar.modul is not a known key"),
    (lambda d: d["stop_order"].remove("sim"), "stop_order must name every service once"),
    (lambda d: d["services"]["lidar"]["env"]["sim"].update(X="{nowhere}"), "unknown placeholder {nowhere}"),
    (lambda d: d["services"]["tracker"].update(profiles=["lab"]), "unknown profile 'lab'"),
    (lambda d: d["services"]["tracker"].update(profiles=["hardware"], env={"sim": {"A": "b"}}),
     "env.sim: the service is not in that profile"),
    (lambda d: d["services"]["tracker"].update(puts="tracks"), "services.tracker.puts must be a list"),
])
def test_a_bad_description_is_refused_with_the_key_named(mutate, says):
    data = yaml.safe_load(stack.DEFAULT_PATH.read_text())
    stack.parse(data)                                   # as it is, it is good
    mutate(data)
    with pytest.raises(UserError, match=re.escape(says)):
        stack.parse(data)


def test_a_placeholder_the_launcher_does_not_give_is_named():
    with pytest.raises(UserError, match=r"services.lidar.env.sim.LIDAR_PORT needs \{lidar_port\}"):
        SPEC.services["lidar"].environment("sim", state_dir="/x")
