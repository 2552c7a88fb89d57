"""Where a simulated device meets its driver: a loopback TCP port (pyserial ``socket://``) or a
pty with a stable symlink (a path pyserial opens like a USB adapter). One client at a time; a new
one replaces the old, as a replugged cable does. Bytes in go to ``on_bytes``; ``write`` sends."""

from __future__ import annotations

import logging
import os
import select
import socket
import threading
import tty
from pathlib import Path
from typing import Callable

log = logging.getLogger("sim.devices")


def parse_tcp(spec: str) -> tuple[str, int]:
    host, _, port = spec.rpartition(":")
    host = host or "127.0.0.1"
    if host not in ("127.0.0.1", "localhost"):
        raise ValueError(f"--tcp {spec}: devices listen on loopback only")
    return "127.0.0.1", int(port)


class SerialEndpoint:
    def __init__(self, on_bytes: Callable[[bytes], None], on_connect: Callable[[], None] = lambda: None,
                 name: str = "device"):
        self.on_bytes = on_bytes
        self.on_connect = on_connect
        self.name = name
        self.connections = 0
        self.url = ""
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._client: socket.socket | None = None
        self._server: socket.socket | None = None
        self._master: int | None = None
        self._slave: int | None = None
        self._link: Path | None = None
        self._thread: threading.Thread | None = None

    # ------------------------------------------------------------------ TCP

    def serve_tcp(self, host: str = "127.0.0.1", port: int = 0) -> str:
        srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        srv.bind((host, port))
        srv.listen(1)
        self._server = srv
        self.port = srv.getsockname()[1]
        self.url = f"socket://127.0.0.1:{self.port}"
        self._thread = threading.Thread(target=self._run_tcp, name=f"{self.name}-tcp", daemon=True)
        self._thread.start()
        return self.url

    def _run_tcp(self) -> None:
        while not self._stop.is_set():
            ready, _, _ = select.select([self._server] + ([self._client] if self._client else []), [], [], 0.1)
            if self._server in ready:
                try:
                    conn, _ = self._server.accept()
                except OSError:
                    continue
                conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                with self._lock:
                    old, self._client = self._client, conn
                if old is not None:
                    old.close()
                self.connections += 1
                log.info("%s: client connected", self.name)
                self.on_connect()
                continue
            client = self._client
            if client is not None and client in ready:
                try:
                    data = client.recv(4096)
                except OSError:
                    data = b""
                if not data:
                    self.drop_client()
                    continue
                self.on_bytes(data)

    # ------------------------------------------------------------------ pty

    def serve_pty(self, link: str | Path) -> str:
        master, slave = os.openpty()
        tty.setraw(slave)
        tty.setraw(master)
        self._master, self._slave = master, slave
        self._link = Path(link)
        if self._link.is_symlink() or self._link.exists():
            self._link.unlink()
        self._link.symlink_to(os.ttyname(slave))
        self.url = str(self._link)
        self._thread = threading.Thread(target=self._run_pty, name=f"{self.name}-pty", daemon=True)
        self._thread.start()
        self.connections = 1
        return self.url

    def _run_pty(self) -> None:
        while not self._stop.is_set():
            master = self._master
            if master is None:                 # unplugged: wait for the replug
                self._stop.wait(0.05)
                continue
            try:
                ready, _, _ = select.select([master], [], [], 0.1)
                data = os.read(master, 4096) if ready else b""
            except (OSError, ValueError):
                continue
            if data:
                self.on_bytes(data)

    def replug_pty(self, down_s: float) -> None:
        """Unplug the pty (the driver's port dies, the path disappears), plug a new one in at
        the same path after ``down_s`` seconds, as a USB adapter pulled and pushed back does."""
        link = self._link
        with self._lock:
            master, slave, self._master, self._slave = self._master, self._slave, None, None
        for fd in (master, slave):
            if fd is not None:
                os.close(fd)
        if link is not None and link.is_symlink():
            link.unlink()
        log.info("%s: pty unplugged", self.name)

        def plug_back() -> None:
            if self._stop.wait(down_s):
                return
            m, s = os.openpty()
            tty.setraw(s)
            tty.setraw(m)
            link.symlink_to(os.ttyname(s))
            with self._lock:
                self._master, self._slave = m, s
            self.connections += 1
            log.info("%s: pty plugged back at %s", self.name, link)
            self.on_connect()

        threading.Thread(target=plug_back, daemon=True).start()

    # ------------------------------------------------------------------ common

    @property
    def connected(self) -> bool:
        return self._client is not None or self._master is not None

    def write(self, data: bytes) -> bool:
        with self._lock:
            try:
                if self._client is not None:
                    self._client.sendall(data)
                    return True
                if self._master is not None:
                    os.write(self._master, data)
                    return True
            except (BlockingIOError, BrokenPipeError, ConnectionResetError, OSError):
                return False
        return False

    def drop_client(self) -> None:
        """Close the current TCP connection (a pulled cable); the server keeps listening."""
        with self._lock:
            client, self._client = self._client, None
        if client is not None:
            client.close()
            log.info("%s: client disconnected", self.name)

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
        self.drop_client()
        for fd in (self._master, self._slave):
            if fd is not None:
                os.close(fd)
        self._master = self._slave = None
        if self._server is not None:
            self._server.close()
        if self._link is not None and self._link.is_symlink():
            self._link.unlink()
