"""``dompi certs``: a site's certificate authority and one certificate per service and robot.

Zenoh's mutual TLS checks both ends against one root (the site CA), and the routers' access
control matches a client by its certificate's common name, so the name *is* the identity:
``<service>.<robot>`` (``planner.r1``), ``router.<robot>`` for a robot's router, and site-wide
``viz``, ``operator`` and ``router.operator`` (the operator's own router). Layout of a
certificate directory (never committed; ``certs/`` is in ``.gitignore``)::

    ca.crt  ca.key            the site CA (keep ca.key off the robots)
    <name>.crt  <name>.key    one pair per subject, the key readable by its owner only

ECDSA P-256 keys, SHA-256 signatures. Rotation: ``dompi certs --dir D --robot r1 --renew``
issues fresh leaf certificates from the same CA (processes pick them up when they restart);
a new CA means issuing every certificate again.
"""

from __future__ import annotations

import datetime as dt
import ipaddress
import os
from dataclasses import dataclass
from pathlib import Path

from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

from . import keys, stack
from .errors import UserError

# The router and the services that run on a robot (config/stack.yaml), each with its own
# certificate ``<service>.<robot>``.
ROBOT_SERVICES = ("router", *(s.name for s in stack.load().services.values() if not s.site_wide))
# Site-wide subjects: they watch or command any robot.
SITE_SUBJECTS = (*(s.name for s in stack.load().services.values() if s.site_wide), "operator",
                 "router.operator")
CA_NAME = "ca"


@dataclass(frozen=True)
class Pair:
    """A certificate and its private key, as files."""

    cert: Path
    key: Path


def pair(directory: Path, name: str) -> Pair:
    return Pair(Path(directory) / f"{name}.crt", Path(directory) / f"{name}.key")


def subject_name(service: str, robot: str) -> str:
    """The certificate name of ``service`` on ``robot`` (``planner.r1``)."""
    keys.check_robot(robot)
    return f"{service}.{robot}"


def _now() -> dt.datetime:
    return dt.datetime.now(dt.timezone.utc)


def _write_key(path: Path, key: ec.EllipticCurvePrivateKey) -> None:
    data = key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                             serialization.NoEncryption())
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "wb") as f:
        f.write(data)
    os.chmod(path, 0o600)


def _write_cert(path: Path, cert: x509.Certificate) -> None:
    path.write_bytes(cert.public_bytes(serialization.Encoding.PEM))


def make_ca(directory: Path, site: str = "dompi", days: int = 3650) -> Pair:
    """A self-signed CA that may sign leaf certificates only (path length 0)."""
    directory.mkdir(parents=True, exist_ok=True)
    key = ec.generate_private_key(ec.SECP256R1())
    name = x509.Name([x509.NameAttribute(NameOID.ORGANIZATION_NAME, site),
                      x509.NameAttribute(NameOID.COMMON_NAME, f"{site} site CA")])
    now = _now()
    cert = (
        x509.CertificateBuilder()
        .subject_name(name).issuer_name(name)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - dt.timedelta(minutes=5))
        .not_valid_after(now + dt.timedelta(days=days))
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(x509.KeyUsage(digital_signature=True, key_cert_sign=True, crl_sign=True,
                                     content_commitment=False, key_encipherment=False,
                                     data_encipherment=False, key_agreement=False,
                                     encipher_only=False, decipher_only=False), critical=True)
        .add_extension(x509.SubjectKeyIdentifier.from_public_key(key.public_key()), critical=False)
        .sign(key, hashes.SHA256())
    )
    out = pair(directory, CA_NAME)
    _write_key(out.key, key)
    _write_cert(out.cert, cert)
    return out


def _load_ca(directory: Path) -> tuple[x509.Certificate, ec.EllipticCurvePrivateKey]:
    ca = pair(directory, CA_NAME)
    if not ca.cert.exists() or not ca.key.exists():
        raise UserError(f"{directory}: no site CA here ({ca.cert.name}, {ca.key.name}); "
                        "run `dompi certs --dir DIR --robot ID` first")
    cert = x509.load_pem_x509_certificate(ca.cert.read_bytes())
    key = serialization.load_pem_private_key(ca.key.read_bytes(), password=None)
    return cert, key


def issue(directory: Path, name: str, hosts: tuple[str, ...] = ("localhost", "127.0.0.1"),
          days: int = 365, not_before: dt.datetime | None = None,
          ca: tuple[x509.Certificate, ec.EllipticCurvePrivateKey] | None = None) -> Pair:
    """A leaf certificate with common name ``name``, signed by the CA in ``directory``.

    ``hosts`` become its subject alternative names (DNS names or IP addresses): a router's
    certificate must name the address clients dial, since they check it; for clients they are
    harmless. ``not_before`` is for tests that need an expired certificate."""
    ca_cert, ca_key = ca or _load_ca(directory)
    key = ec.generate_private_key(ec.SECP256R1())
    start = not_before or (_now() - dt.timedelta(minutes=5))
    sans: list[x509.GeneralName] = []
    for host in hosts:
        try:
            sans.append(x509.IPAddress(ipaddress.ip_address(host)))
        except ValueError:
            sans.append(x509.DNSName(host))
    cert = (
        x509.CertificateBuilder()
        .subject_name(x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, name)]))
        .issuer_name(ca_cert.subject)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(start)
        .not_valid_after(start + dt.timedelta(days=days))
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .add_extension(x509.KeyUsage(digital_signature=True, key_cert_sign=False, crl_sign=False,
                                     content_commitment=False, key_encipherment=False,
                                     data_encipherment=False, key_agreement=False,
                                     encipher_only=False, decipher_only=False), critical=True)
        .add_extension(x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH,
                                              ExtendedKeyUsageOID.CLIENT_AUTH]), critical=False)
        .add_extension(x509.SubjectAlternativeName(sans), critical=False)
        .add_extension(x509.AuthorityKeyIdentifier.from_issuer_public_key(ca_key.public_key()),
                       critical=False)
        .sign(ca_key, hashes.SHA256())
    )
    out = pair(directory, name)
    _write_key(out.key, key)
    _write_cert(out.cert, cert)
    return out


def site(directory: Path, robots: list[str], hosts: tuple[str, ...] = ("localhost", "127.0.0.1"),
         days: int = 365, renew: bool = False) -> list[str]:
    """The CA (made once) and every subject's certificate for ``robots``; returns the names
    written. Existing certificates are kept unless ``renew``."""
    directory = Path(directory)
    if not pair(directory, CA_NAME).cert.exists():
        make_ca(directory)
    ca = _load_ca(directory)
    names = [subject_name(s, r) for r in robots for s in ROBOT_SERVICES] + list(SITE_SUBJECTS)
    written = []
    for name in names:
        if pair(directory, name).cert.exists() and not renew:
            continue
        issue(directory, name, hosts=hosts, days=days, ca=ca)
        written.append(name)
    return written


def cli(args) -> int:
    directory = Path(args.dir)
    for robot in args.robot:
        try:
            keys.check_robot(robot)
        except ValueError as exc:
            raise UserError(str(exc)) from None
    hosts = tuple(dict.fromkeys(["localhost", "127.0.0.1", *args.host]))
    written = site(directory, args.robot, hosts=hosts, days=args.days, renew=args.renew)
    kept = len(ROBOT_SERVICES) * len(args.robot) + len(SITE_SUBJECTS) - len(written)
    print(f"{directory}: CA {pair(directory, CA_NAME).cert.name}; wrote {len(written)} "
          f"certificate(s){', kept ' + str(kept) if kept else ''}; hosts {', '.join(hosts)}")
    for name in written:
        print(f"  {name}")
    return 0
