"""The embedded Zenoh router: zenoh-python in router mode, the same core as zenohd.

It reads ``config/zenoh-router.json5`` (the file the eclipse/zenoh container uses too), so a
laptop, CI and the robot run one router configuration; ``--listen`` replaces its endpoints.
"""

from __future__ import annotations

import json
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import zenoh

from . import logs
from .config import ConfigError, load
from .node import _short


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


def run(config_path: str | None = None, listen: list[str] | None = None,
        stop: threading.Event | None = None) -> int:
    """Serve until SIGINT/SIGTERM (or ``stop`` is set); returns a process exit code."""
    log = logs.setup("router")
    params = load()
    path = Path(config_path) if config_path else params.resolve(params.zenoh.router_config)
    cfg = router_config(path, listen)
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
    try:
        while not (flag["stop"] or stopping.is_set()):
            time.sleep(0.05)
    finally:
        session.close()
        log.info("stopped")
    return 0


def cli(args) -> int:
    return run(args.config, args.listen)


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago (for tests and benches)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class RouterProcess:
    """``dompi router`` as a child process on a loopback port, ready when :meth:`start` returns."""

    def __init__(self, port: int | None = None, log_path: Path | None = None):
        self.port = port or free_port()
        self.endpoint = f"tcp/127.0.0.1:{self.port}"
        self.log_path = log_path
        self.proc = None

    def start(self, timeout_s: float = 15.0) -> "RouterProcess":
        out = open(self.log_path, "ab") if self.log_path else subprocess.DEVNULL
        try:
            self.proc = subprocess.Popen(
                [sys.executable, "-m", "dompi", "router", "--listen", self.endpoint],
                stdout=out, stderr=out, stdin=subprocess.DEVNULL,
            )
        finally:
            if out is not subprocess.DEVNULL:
                out.close()  # the child holds its own descriptor
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"router on {self.endpoint} exited with {self.proc.returncode}")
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
