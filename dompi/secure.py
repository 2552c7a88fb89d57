"""The secure profile's Zenoh settings: mutual TLS against the site CA for every link.

A node is secure when ``zenoh.certs`` names a ``dompi certs`` directory (``DOMPI_CERTS``
overrides): it then dials its router over ``tls/…`` with the certificate of its identity —
``<service>.<robot>`` for a robot's service, ``viz`` for the view, ``operator`` for every tool
(``dompi goal``, ``nodes``, ``up``'s monitor) unless ``zenoh.identity`` says otherwise. The
router adds the access control of :mod:`dompi.access`; see the README's "Running across machines".
"""

from __future__ import annotations

import json
from pathlib import Path

import zenoh

from . import access, keys
from .errors import UserError


def identity(node_name: str, robot: str, configured: str = "") -> str:
    """The certificate name a node presents."""
    if configured:
        return configured
    role = access.ROLES.get(node_name)
    if role is not None and not role.site_wide:
        keys.check_robot(robot)
        return f"{node_name}.{robot}"
    return "viz" if node_name == "viz" else "operator"


def _files(directory: str, name: str, key: str) -> tuple[Path, Path, Path]:
    """The CA's certificate and ``name``'s pair, in the layout ``dompi.certs`` writes."""
    d = Path(directory)
    ca, cert, private = d / "ca.crt", d / f"{name}.crt", d / f"{name}.key"
    for path in (ca, cert, private):
        if not path.is_file():
            raise UserError(f"{key}: {path} is missing (make the site's certificates with "
                            f"`dompi certs --dir {d} --robot ROBOT`)")
    return ca, cert, private


def check_endpoint(endpoint: str, key: str = "zenoh.router") -> None:
    if not endpoint.startswith("tls/"):
        raise UserError(f"{key}: {endpoint} is not a tls/ endpoint, and zenoh.certs is set "
                        "(the secure profile speaks TLS only)")


def client_tls(cfg: zenoh.Config, directory: str, name: str) -> None:
    """Dial with ``name``'s certificate; trust only the site CA; the router must show one too."""
    ca, cert, private = _files(directory, name, "zenoh.certs")
    cfg.insert_json5("transport/link/tls/root_ca_certificate", json.dumps(str(ca)))
    cfg.insert_json5("transport/link/tls/enable_mtls", "true")
    cfg.insert_json5("transport/link/tls/connect_certificate", json.dumps(str(cert)))
    cfg.insert_json5("transport/link/tls/connect_private_key", json.dumps(str(private)))


def router_tls(cfg: zenoh.Config, directory: str, name: str, robots: list[str],
               peers: list[str], seen_at: str | None = None) -> None:
    """Listen (and dial other routers) with ``name``'s certificate, clients must show theirs,
    and allow each subject only what :mod:`dompi.access` says. ``seen_at``: the directory's
    path where the router will run (a container's mount), for a config written to a file."""
    ca, cert, private = _files(directory, name, "--certs")
    if seen_at:
        ca, cert, private = (Path(seen_at) / p.name for p in (ca, cert, private))
    cfg.insert_json5("transport/link/tls/root_ca_certificate", json.dumps(str(ca)))
    cfg.insert_json5("transport/link/tls/enable_mtls", "true")
    for side in ("listen", "connect"):
        cfg.insert_json5(f"transport/link/tls/{side}_certificate", json.dumps(str(cert)))
        cfg.insert_json5(f"transport/link/tls/{side}_private_key", json.dumps(str(private)))
    cfg.insert_json5("access_control", json.dumps(access.router_acl(robots, peers)))
