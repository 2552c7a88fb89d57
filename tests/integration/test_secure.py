"""The secure profile on one machine: a real `dompi router --certs` (mutual TLS, access control
deny by default), real clients, the real base bridge on the simulated chassis.

Who is refused and how: a client with no certificate, one from another CA, an expired one, a
plain TCP client on the TLS port (each refused by the TLS layer, counted in the router's log),
a valid `viz` certificate putting cmd_vel, anyone but the planner declaring the planner's
token, and one robot's planner writing another robot's keys (each dropped by the router's
access control: the robot does not move)."""

from __future__ import annotations

import datetime as dt
import json
import os
import shutil
import subprocess
import sys
import time

import pytest
import zenoh
from conftest import HELPERS, Proc, wait_until

from dompi import certs
from dompi.router import RouterProcess
from sim.devices.chassis import SimulatedChassis

ROBOT = "s1"


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    base = tmp_path_factory.mktemp("site")
    good = base / "certs"
    certs.site(good, [ROBOT, "s2"])
    other = base / "other"                       # a different CA with the same names
    certs.site(other, [ROBOT])
    expired = base / "expired"                   # our CA, but a certificate out of date
    expired.mkdir()
    for name in ("ca.crt", "ca.key"):
        shutil.copy(good / name, expired / name)
    certs.issue(expired, f"planner.{ROBOT}", days=30,
                not_before=dt.datetime.now(dt.timezone.utc) - dt.timedelta(days=400))
    return {"good": good, "other": other, "expired": expired}


@pytest.fixture(scope="module")
def secure_router(site, tmp_path_factory):
    log = tmp_path_factory.mktemp("secure-router") / "router.log"
    router = RouterProcess(log_path=log, certs=site["good"], robots=[ROBOT, "s2"]).start()
    yield router
    router.stop()


def _try_client(endpoint: str, trust=None, directory=None, name=None, tls=True) -> bool:
    """Whether a bare zenoh client that trusts ``trust``'s CA and shows ``directory``'s ``name``
    certificate (none: no certificate at all) gets a session (1 s to try)."""
    cfg = zenoh.Config()
    cfg.insert_json5("mode", '"client"')
    cfg.insert_json5("connect/endpoints", json.dumps([endpoint]))
    cfg.insert_json5("connect/timeout_ms", "1000")
    cfg.insert_json5("scouting/multicast/enabled", "false")
    if tls:
        cfg.insert_json5("transport/link/tls/root_ca_certificate", json.dumps(str(trust / "ca.crt")))
        cfg.insert_json5("transport/link/tls/enable_mtls", "true" if name else "false")
        if name:
            cfg.insert_json5("transport/link/tls/connect_certificate", json.dumps(str(directory / f"{name}.crt")))
            cfg.insert_json5("transport/link/tls/connect_private_key", json.dumps(str(directory / f"{name}.key")))
    try:
        session = zenoh.open(cfg)
    except zenoh.ZError:
        return False
    session.close()
    return True


def test_clients_without_a_valid_certificate_are_refused_and_counted(site, secure_router):
    ep = secure_router.endpoint
    before = secure_router.log().count("refused a TLS connection")
    good = site["good"]
    assert not _try_client(ep, good)                                        # no certificate
    assert not _try_client(ep, good, site["other"], f"planner.{ROBOT}")     # another site's CA
    assert not _try_client(ep, good, site["expired"], f"planner.{ROBOT}")   # expired
    assert not _try_client(f"tcp/127.0.0.1:{secure_router.port}", tls=False)   # not TLS at all
    assert _try_client(ep, good, good, f"planner.{ROBOT}")         # and the router still serves
    wait_until(lambda: secure_router.log().count("refused a TLS connection") >= before + 4, 5)
    log = secure_router.log()
    print(log)
    assert log.count("refused a TLS connection") >= before + 4
    for reason in ("no certificates", "expired", "InvalidContentType"):
        assert reason in log, reason
    assert "BadSignature" in log or "UnknownIssuer" in log     # signed by another CA
    assert secure_router.proc.poll() is None


def _client(site, router, role: str, *args: str, identity: str, robot: str = ROBOT, name: str) -> Proc:
    env = dict(os.environ, DOMPI_ROUTER=router.endpoint, DOMPI_ROBOT=robot, PYTHONUNBUFFERED="1",
               DOMPI_CERTS=str(site["good"]), DOMPI__ZENOH__IDENTITY=identity)
    return Proc([sys.executable, str(HELPERS), role, *args], env, router.log_path.parent, name)


def test_only_the_planner_moves_the_robot(site, secure_router):
    chassis = SimulatedChassis()
    chassis.serve_tcp()
    chassis.start()
    env = dict(os.environ, DOMPI_ROUTER=secure_router.endpoint, DOMPI_ROBOT=ROBOT, PYTHONUNBUFFERED="1",
               DOMPI_CERTS=str(site["good"]), CAN_INTERFACE="slcan", CAN_CHANNEL=chassis.adapter.endpoint.url,
               DOMPI__SAFETY__ENABLED="false", DOMPI__NODE__LOG_THROTTLE_S="0.5")
    bridge = Proc([sys.executable, "-m", "services.base_bridge"], env, secure_router.log_path.parent, "bridge")
    strangers = []
    try:
        assert bridge.wait_for("connected to tls/", 20, stream="stderr"), bridge.stderr()
        # Each stranger publishes 0.6 m/s as "planner" (it declares the planner's token too).
        for identity, robot in (("viz", ROBOT), ("operator", ROBOT), (f"tracker.{ROBOT}", ROBOT),
                                ("planner.s2", ROBOT)):
            strangers.append(_client(site, secure_router, "cmd_pub", "0.6", "0.0", identity=identity,
                                     robot=robot, name=f"stranger-{identity}"))
        assert all(s.wait_for("ready", 20) for s in strangers)
        time.sleep(3.0)
        moving = [c for c in chassis.commands if c[1] != 0.0]
        assert moving == [], f"a stranger moved the robot: {moving[:3]}"
        assert "planner is alive" not in bridge.stderr()     # no stranger's token reached the bridge
        assert "cmd_vel dropped" not in bridge.stderr()      # nor their cmd_vel: the router denied it
        for s in strangers:
            s.close()
        planner = _client(site, secure_router, "cmd_pub", "0.6", "0.0", identity=f"planner.{ROBOT}",
                          name="planner")
        strangers.append(planner)
        assert wait_until(lambda: any(c[1] > 0.5 for c in chassis.commands), 10), bridge.stderr()
        assert "planner is alive" in bridge.stderr()
    finally:
        for s in strangers:
            s.close()
        bridge.close()
        chassis.close()


def test_bench_bus_secure_reports_tls_beside_tcp(tmp_path):
    out = tmp_path / "bus.json"
    env = {k: v for k, v in os.environ.items() if k != "DOMPI_CERTS"}
    proc = subprocess.run([sys.executable, "-m", "dompi", "bench", "bus", "--secure", "--count", "200",
                           "--warmup", "20", "--json", str(out)], env=env, capture_output=True,
                          text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    for link in ("tcp", "tls"):
        for kind in ("scan", "cmd_vel"):
            r = data[link][kind]
            assert r["count"] > 150, (link, kind, r)       # through the access control too
            assert 0 < r["p50_ms"] <= r["p99_ms"] <= r["max_ms"] < 1000
    assert "| scan | tls + access control |" in proc.stdout


def test_a_written_router_config_is_the_secure_router(site, tmp_path):
    """`dompi router --write-config` (what the compose file's zenohd reads) serves the same
    profile: a planner's certificate gets in, a client without one does not."""
    from dompi.router import free_port

    port = free_port()
    conf = tmp_path / "router.json5"
    made = subprocess.run([sys.executable, "-m", "dompi", "router", "--certs", str(site["good"]),
                           "--robot", ROBOT, "--listen", f"tls/localhost:{port}", "--write-config",
                           str(conf)], capture_output=True, text=True, timeout=60)
    assert made.returncode == 0, made.stderr
    text = conf.read_text()
    assert '"default_permission": "deny"' in text and '"enable_mtls": true' in text
    log = tmp_path / "router.log"
    with open(log, "wb") as out:
        router = subprocess.Popen([sys.executable, "-m", "dompi", "router", "--config", str(conf)],
                                  stdout=out, stderr=out, stdin=subprocess.DEVNULL)
    try:
        assert wait_until(lambda: "listening on" in log.read_text(), 20), log.read_text()
        ep = f"tls/localhost:{port}"
        assert _try_client(ep, site["good"], site["good"], f"planner.{ROBOT}")
        assert not _try_client(ep, site["good"])
    finally:
        router.terminate()
        router.wait(10)


def test_the_compose_secure_env_points_every_service_at_tls():
    exe = shutil.which("docker-compose")
    assert exe, "docker-compose missing: run scripts/install-system-deps"
    root = HELPERS.parents[2]
    r = subprocess.run([exe, "--env-file", str(root / "config" / "secure.env"), "-f",
                        str(root / "docker-compose.yml"), "--profile", "hardware", "config"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    import yaml
    services = yaml.safe_load(r.stdout)["services"]
    for name in ("planner", "tracker", "lidar-hw", "base_bridge-hw"):
        env = services[name]["environment"]
        assert env["DOMPI_ROUTER"].startswith("tls/") and env["DOMPI_CERTS"] == "/etc/dompi/certs", name
        assert any(v["target"] == "/etc/dompi/certs" if isinstance(v, dict) else
                   v.endswith(":/etc/dompi/certs:ro") for v in services[name]["volumes"]), name
    assert "certs/router.json5" in json.dumps(services["router"]["volumes"])   # the written config
