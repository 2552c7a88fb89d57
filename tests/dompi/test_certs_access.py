"""The site's certificates (dompi certs) and the router's access rules built from the roles."""

from __future__ import annotations

import datetime as dt
import stat

import pytest
from cryptography import x509
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import NameOID

from dompi import access, certs, secure
from dompi.errors import UserError


def _load(path):
    return x509.load_pem_x509_certificate(path.read_bytes())


def test_every_subject_gets_a_certificate_signed_by_the_site_ca(tmp_path):
    written = certs.site(tmp_path, ["r1", "r2"], hosts=("localhost", "10.1.0.1"))
    assert "planner.r1" in written and "base_bridge.r2" in written and "router.operator" in written
    ca = _load(tmp_path / "ca.crt")
    leaf = _load(tmp_path / "planner.r1.crt")
    assert leaf.subject.get_attributes_for_oid(NameOID.COMMON_NAME)[0].value == "planner.r1"
    # signed by the CA: verify the signature with the CA's public key
    ca.public_key().verify(leaf.signature, leaf.tbs_certificate_bytes, ec.ECDSA(leaf.signature_hash_algorithm))
    sans = leaf.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    assert "localhost" in sans.get_values_for_type(x509.DNSName)
    assert [str(ip) for ip in sans.get_values_for_type(x509.IPAddress)] == ["10.1.0.1"]
    assert not leaf.extensions.get_extension_for_class(x509.BasicConstraints).value.ca
    assert ca.extensions.get_extension_for_class(x509.BasicConstraints).value.ca
    for key in ("ca.key", "planner.r1.key"):
        assert stat.S_IMODE((tmp_path / key).stat().st_mode) == 0o600


def test_a_second_run_keeps_the_certificates_and_renew_issues_new_ones(tmp_path):
    certs.site(tmp_path, ["r1"])
    serial = _load(tmp_path / "planner.r1.crt").serial_number
    ca_serial = _load(tmp_path / "ca.crt").serial_number
    assert certs.site(tmp_path, ["r1"]) == []
    assert _load(tmp_path / "planner.r1.crt").serial_number == serial
    assert "planner.r1" in certs.site(tmp_path, ["r1"], renew=True)
    assert _load(tmp_path / "planner.r1.crt").serial_number != serial
    assert _load(tmp_path / "ca.crt").serial_number == ca_serial      # the same CA signs


def test_an_expired_certificate_can_be_made_for_tests(tmp_path):
    certs.make_ca(tmp_path)
    old = dt.datetime.now(dt.timezone.utc) - dt.timedelta(days=400)
    cert = _load(certs.issue(tmp_path, "planner.r1", not_before=old, days=30).cert)
    assert cert.not_valid_after_utc < dt.datetime.now(dt.timezone.utc)


def test_issuing_without_a_ca_says_how_to_make_one(tmp_path):
    with pytest.raises(UserError, match="no site CA here"):
        certs.issue(tmp_path, "planner.r1")


def _policy(acl, cn):
    subject = next(s["id"] for s in acl["subjects"] if s["cert_common_names"] == [cn])
    ids = next(p["rules"] for p in acl["policies"] if p["subjects"] == [subject])
    return [r for r in acl["rules"] if r["id"] in ids]


def _allowed(acl, cn, message, flow, key):
    """Whether ``cn`` may do ``message`` on exactly ``key`` by a literal rule (deny wins)."""
    import fnmatch
    hits = [r for r in _policy(acl, cn) if message in r["messages"] and flow in r["flows"]
            and any(fnmatch.fnmatchcase(key, k.replace("**", "*")) for k in r["key_exprs"])]
    return bool(hits) and all(r["permission"] == "allow" for r in hits)


def test_each_subject_may_put_what_its_service_puts_and_nothing_else():
    acl = access.router_acl(["r1", "r2"])
    assert acl["default_permission"] == "deny" and acl["enabled"]
    assert _allowed(acl, "planner.r1", "put", "ingress", "dompi/r1/cmd_vel")
    assert not _allowed(acl, "planner.r1", "put", "ingress", "dompi/r2/cmd_vel")   # another robot's
    assert not _allowed(acl, "viz", "put", "ingress", "dompi/r1/cmd_vel")
    assert _allowed(acl, "viz", "put", "egress", "dompi/r1/scan")                   # it may watch
    assert not _allowed(acl, "base_bridge.r1", "put", "ingress", "dompi/r1/cmd_vel")
    assert _allowed(acl, "base_bridge.r1", "put", "ingress", "dompi/r1/odom")
    assert _allowed(acl, "operator", "put", "ingress", "dompi/r2/goal")
    assert not _allowed(acl, "operator", "put", "ingress", "dompi/r1/cmd_vel")
    assert _allowed(acl, "lidar.r1", "put", "ingress", "dompi/r1/scan")
    assert not _allowed(acl, "lidar.r1", "put", "ingress", "dompi/r1/odom")


def test_only_the_planner_declares_the_planner_s_token():
    acl = access.router_acl(["r1"])
    assert _allowed(acl, "planner.r1", "liveliness_token", "ingress", "dompi/r1/health/planner")
    for cn in ("viz", "operator", "tracker.r1", "base_bridge.r1"):
        assert not _allowed(acl, cn, "liveliness_token", "ingress", "dompi/r1/health/planner"), cn
    assert _allowed(acl, "operator", "liveliness_token", "ingress", "dompi/r1/health/goal")
    assert _allowed(acl, "base_bridge.r1", "declare_liveliness_subscriber", "ingress",
                    "dompi/r1/health/planner")
    assert _allowed(acl, "planner.r1", "declare_liveliness_subscriber", "ingress",   # hold_without
                    "dompi/r1/health/viz")
    assert not _allowed(acl, "lidar.r1", "declare_liveliness_subscriber", "ingress", "dompi/r1/health/viz")


def test_a_peer_router_speaks_for_whom_it_serves():
    acl = access.router_acl(["r1"], ["router.operator"])
    assert _allowed(acl, "router.operator", "put", "ingress", "dompi/r1/goal")
    assert not _allowed(acl, "router.operator", "put", "ingress", "dompi/r1/cmd_vel")
    op = access.router_acl(["r1"], ["router.r1"])
    assert _allowed(op, "router.r1", "put", "ingress", "dompi/r1/cmd_vel")
    with pytest.raises(ValueError, match="router.<robot>"):
        access.router_acl(["r1"], ["planner.r1"])


def test_a_node_presents_its_own_name_and_tools_the_operator_s():
    assert secure.identity("planner", "r1") == "planner.r1"
    assert secure.identity("base_bridge", "r7") == "base_bridge.r7"
    assert secure.identity("viz", "r1") == "viz"
    assert secure.identity("goal", "r1") == "operator"
    assert secure.identity("planner", "r1", "planner.r2") == "planner.r2"
