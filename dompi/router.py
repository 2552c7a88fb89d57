"""The embedded Zenoh router: zenoh-python in router mode, the same core as zenohd.

It reads ``config/zenoh-router.json5`` (the file the eclipse/zenoh container uses too), so a
laptop, CI and the robot run one router configuration; ``--listen`` replaces its endpoints.
``--certs DIR`` is the secure profile: TLS with mutual authentication against the site CA on
every link, and the access control of :mod:`dompi.access` (deny by default). The TLS layer's
refusals (no certificate, another CA, expired, not TLS at all) are counted and said in one line
each; ``--print-config`` shows the configuration the router would run with; ``--write-config FILE``
writes it as a file that ``dompi router --config`` and zenohd (the compose file's router) read.
"""

from __future__ import annotations

import json
import os
import random
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import zenoh

from . import logs, secure
from .config import ConfigError, load
from .node import DROP_WAIT_KEY, _short

_ANSI = re.compile(r"\x1b\[[0-9;]*m")
_TLS_REFUSAL = re.compile(r"WARN .*zenoh_link_tls\S*: (.*?)(?:\. Hint:.*)?$")


class TlsRefusals:
    """Zenoh says a refused TLS handshake as a warning on stdout (its tracing output); this
    takes the process's stdout over, counts those lines and says each in our own words, and
    passes the rest on."""

    def __init__(self, log):
        self.log = log
        self.count = 0
        sys.stdout.flush()
        read_fd, write_fd = os.pipe()
        out_fd = os.dup(1)
        os.dup2(write_fd, 1)
        os.close(write_fd)
        self._out = os.fdopen(out_fd, "w", buffering=1)
        self._reader = threading.Thread(target=self._read, args=(read_fd,), daemon=True,
                                        name="tls-refusals")
        self._reader.start()

    def _read(self, fd: int) -> None:
        with os.fdopen(fd, "r", errors="replace") as lines:
            for line in lines:
                m = _TLS_REFUSAL.search(_ANSI.sub("", line.rstrip()))
                if m:
                    self.count += 1
                    self.log.warning("refused a TLS connection (%d so far): %s", self.count, m.group(1))
                else:
                    self._out.write(line)


def router_config(path: Path, listen: list[str] | None = None) -> zenoh.Config:
    try:
        cfg = zenoh.Config.from_file(str(path))
    except (zenoh.ZError, OSError, ValueError) as exc:
        raise ConfigError(f"{path}: not a usable zenoh router config: {_short(exc)}") from None
    cfg.insert_json5("mode", '"router"')
    cfg.insert_json5("scouting/multicast/enabled", "false")
    if listen:
        cfg.insert_json5("listen/endpoints", json.dumps(listen))
    return cfg


def secure_config(cfg: zenoh.Config, certs: str, robots: list[str], identity: str,
                  peers: list[str] = (), connect: list[str] = (), certs_at: str | None = None) -> None:
    """The secure profile on top of a router config: its endpoints must be ``tls/``."""
    for ep in json.loads(cfg.get_json("listen/endpoints")) + list(connect):
        secure.check_endpoint(ep, "--listen/--connect")
    secure.router_tls(cfg, certs, identity, robots, list(peers), certs_at)
    if connect:
        cfg.insert_json5("connect/endpoints", json.dumps(list(connect)))
        # a lost peer router is dialled again soon and often, as the nodes do
        cfg.insert_json5("connect/retry", json.dumps({"period_init_ms": 200, "period_max_ms": 1000,
                                                      "period_increase_factor": 1.5}))
        cfg.insert_json5("connect/timeout_ms", json.dumps({"router": -1, "peer": -1, "client": 0}))


def _pruned(value):
    """A config section without its unset (null) keys: what a hand-written file would say."""
    if isinstance(value, dict):
        return {k: _pruned(v) for k, v in value.items() if v is not None and _pruned(v) != {}}
    return value


def effective_config(cfg: zenoh.Config, secure_profile: bool) -> dict:
    """The parts of a router config that dompi sets, as a file would hold them."""
    out = {"mode": "router",
           "listen": {"endpoints": json.loads(cfg.get_json("listen/endpoints"))},
           "connect": {"endpoints": json.loads(cfg.get_json("connect/endpoints"))},
           "scouting": {"multicast": {"enabled": False},
                        "gossip": {"enabled": json.loads(cfg.get_json("scouting/gossip/enabled"))}},
           "timestamping": _pruned(json.loads(cfg.get_json("timestamping"))),
           "transport": {"link": {"tx": {"queue": {"congestion_control": {"drop": {
               "wait_before_drop": json.loads(cfg.get_json(DROP_WAIT_KEY))}}}}}}}
    if secure_profile:
        retry = _pruned(json.loads(cfg.get_json("connect/retry")))
        if retry:
            out["connect"]["retry"] = retry
        out["transport"]["link"]["tls"] = _pruned(json.loads(cfg.get_json("transport/link/tls")))
        out["access_control"] = json.loads(cfg.get_json("access_control"))
    return out


def run(config_path: str | None = None, listen: list[str] | None = None,
        stop: threading.Event | None = None, certs: str | None = None,
        robots: list[str] | None = None, identity: str | None = None,
        peers: list[str] = (), connect: list[str] = (), print_config: bool = False,
        write_config: str | None = None, certs_at: str | None = None) -> int:
    """Serve until SIGINT/SIGTERM (or ``stop`` is set); returns a process exit code."""
    log = logs.setup("router")
    params = load()
    path = Path(config_path) if config_path else params.resolve(params.zenoh.router_config)
    cfg = router_config(path, listen)
    robots = robots or [params.robot]
    identity = identity or f"router.{robots[0]}"
    if certs:
        secure_config(cfg, certs, robots, identity, peers, connect, certs_at)
    if print_config or write_config:
        text = json.dumps(effective_config(cfg, bool(certs)), indent=2) + "\n"
        if write_config:
            Path(write_config).write_text(
                "// Written by `dompi router --write-config`: the zenoh router's configuration, for\n"
                "// `dompi router --config FILE` or zenohd -c FILE (the eclipse/zenoh container).\n" + text)
            log.info("wrote %s", write_config)
        else:
            print(text, end="")
        return 0
    refusals = None
    if certs:
        refusals = TlsRefusals(log)
        zenoh.init_log_from_env_or("warn")
    endpoints = json.loads(cfg.get_json("listen/endpoints"))
    stopping = stop or threading.Event()
    flag = {"stop": False}

    def on_signal(_signum, _frame):
        flag["stop"] = True  # a flag only: no locks inside a signal handler

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, on_signal)
        signal.signal(signal.SIGTERM, on_signal)
    try:
        session = zenoh.open(cfg)
    except zenoh.ZError as exc:
        log.error("cannot listen on %s: %s", ", ".join(endpoints), _short(exc))
        return 1
    # Tests and `dompi up` wait for this exact line before starting services.
    log.info("listening on %s (config %s)", ", ".join(endpoints), path)
    if certs:
        acl = json.loads(cfg.get_json("access_control"))
        log.info("secure: mutual TLS against %s as %s; access control deny by default, %d "
                 "subjects (%s)", Path(certs) / "ca.crt", identity,
                 len(acl["subjects"]), ", ".join(c for s in acl["subjects"] for c in s["cert_common_names"]))
    try:
        while not (flag["stop"] or stopping.is_set()):
            time.sleep(0.05)
    finally:
        session.close()
        log.info("stopped%s", f" ({refusals.count} TLS connection(s) refused)" if refusals else "")
    return 0


def cli(args) -> int:
    secure_only = [o for o, v in (("--robot", args.robot), ("--identity", args.identity),
                                  ("--peer", args.peer), ("--connect", args.connect)) if v]
    if secure_only and not args.certs:
        raise ConfigError(f"{secure_only[0]} needs --certs (it is part of the secure profile)")
    if args.certs_at and not (args.write_config or args.print_config):
        raise ConfigError("--certs-at is for a config written elsewhere: give --write-config FILE")
    return run(args.config, args.listen, certs=args.certs, robots=args.robot,
               identity=args.identity, peers=args.peer or [], connect=args.connect or [],
               print_config=args.print_config, write_config=args.write_config,
               certs_at=args.certs_at)


_FREE_PORT_FLOOR = 20000   # below it: well-known and registered services' ports
_HANDED_OUT: set[int] = set()


def _ephemeral_range() -> tuple[int, int]:
    try:
        lo, hi = Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split()
        return int(lo), int(hi)
    except (OSError, ValueError):
        return 32768, 60999


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago (for tests and benches), drawn below
    the kernel's ephemeral range. A port from ``bind(0)`` is an ephemeral one, and before its
    server binds it any outgoing connection (a service dialling the router) may be given it as
    its own local port: the server then fails with "address already in use"."""
    lo, _ = _ephemeral_range()
    top = min(lo, 65536) - 1
    if top > _FREE_PORT_FLOOR + 1000:
        rng = random.SystemRandom()
        for _ in range(200):
            port = rng.randint(_FREE_PORT_FLOOR, top)
            if port in _HANDED_OUT:      # one process's draws (router, chassis, lidar) never meet
                continue
            with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
                try:
                    s.bind(("127.0.0.1", port))
                except OSError:
                    continue
                _HANDED_OUT.add(port)
                return port
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class RouterProcess:
    """``dompi router`` as a child process on a loopback port, ready when :meth:`start` returns.
    With ``certs`` it is the secure profile's router (``tls/localhost:PORT``), ready once it
    logs that it listens (a bare TCP probe would be a refused TLS client)."""

    def __init__(self, port: int | None = None, log_path: Path | None = None,
                 certs: str | Path | None = None, robots: list[str] | None = None,
                 extra: list[str] | None = None, env: dict | None = None):
        self.port = port or free_port()
        self.certs = certs
        self.endpoint = f"tls/localhost:{self.port}" if certs else f"tcp/127.0.0.1:{self.port}"
        if certs and log_path is None:
            raise ValueError("a secure RouterProcess needs a log_path (readiness is its log line)")
        self.log_path = log_path
        self.argv = [sys.executable, "-m", "dompi", "router", "--listen", self.endpoint]
        if certs:
            self.argv += ["--certs", str(certs)] + [a for r in (robots or []) for a in ("--robot", r)]
        self.argv += extra or []
        self.env = env
        self.proc = None

    def log(self) -> str:
        return Path(self.log_path).read_text(errors="replace") if self.log_path else ""

    def start(self, timeout_s: float = 15.0) -> "RouterProcess":
        out = open(self.log_path, "ab") if self.log_path else subprocess.DEVNULL
        try:
            self.proc = subprocess.Popen(self.argv, stdout=out, stderr=out,
                                         stdin=subprocess.DEVNULL, env=self.env)
        finally:
            if out is not subprocess.DEVNULL:
                out.close()  # the child holds its own descriptor
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"router on {self.endpoint} exited with {self.proc.returncode}")
            if self.certs:
                if "listening on" in self.log():
                    return self
                time.sleep(0.05)
                continue
            try:
                with socket.create_connection(("127.0.0.1", self.port), timeout=0.2):
                    return self
            except OSError:
                time.sleep(0.05)
        self.stop()
        raise RuntimeError(f"router on {self.endpoint} did not start within {timeout_s} s")

    def stop(self, timeout_s: float = 5.0) -> int | None:
        if self.proc is None or self.proc.poll() is not None:
            return None if self.proc is None else self.proc.returncode
        self.proc.terminate()
        try:
            return self.proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return self.proc.wait()

    def __enter__(self) -> "RouterProcess":
        return self.start()

    def __exit__(self, *_exc) -> None:
        self.stop()
