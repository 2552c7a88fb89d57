"""Test hosts made of Linux network namespaces: each host a namespace with one interface
(``eth0``) on a bridge that lives in a namespace of its own (the switch), addresses only inside
them, nothing in the machine's own namespace. Everything is removed by :meth:`Hosts.remove`,
also when a test fails (the fixture calls it in ``finally``; the namespaces' names carry the
test process's pid, so a crashed run's are found and removed by the next)."""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

SUBNET = "10.231.0"


def root_reason() -> str | None:
    """Why namespace tests cannot run here, or None."""
    if os.geteuid() != 0:
        return "the multi-host tests make network namespaces: they need root (CI runs as root)"
    if not shutil.which("ip") or not shutil.which("tc"):
        return "the multi-host tests need iproute2's ip and tc (scripts/install-system-deps)"
    return None


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(["ip", *args], capture_output=True, text=True, check=check)


def _stale_namespaces() -> list[str]:
    names = _ip("netns", "list", check=False).stdout.split()
    mine = []
    for name in names:
        if not name.startswith("dompi-t"):
            continue
        pid = name[len("dompi-t"):].split("-", 1)[0]
        if pid.isdigit() and not Path(f"/proc/{pid}").exists():
            mine.append(name)
    return mine


class Hosts:
    """``Hosts(["robot", "compute", "operator"])``: host i has address 10.231.0.(i+1)."""

    def __init__(self, names: list[str]):
        self.names = list(names)
        self.prefix = f"dompi-t{os.getpid()}-"
        self.switch = self.prefix + "switch"
        self.procs: list[subprocess.Popen] = []
        self.shaping: dict[str, str] = {}

    def ns(self, host: str) -> str:
        return self.prefix + host

    def address(self, host: str) -> str:
        return f"{SUBNET}.{self.names.index(host) + 1}"

    def make(self) -> "Hosts":
        for stale in _stale_namespaces():
            _ip("netns", "delete", stale, check=False)
        _ip("netns", "add", self.switch)
        _ip("-n", self.switch, "link", "add", "br0", "type", "bridge")
        _ip("-n", self.switch, "link", "set", "br0", "up")
        for host in self.names:
            ns = self.ns(host)
            _ip("netns", "add", ns)
            _ip("-n", ns, "link", "set", "lo", "up")
            port = self.port(host)
            _ip("-n", self.switch, "link", "add", port, "type", "veth", "peer", "name", "eth0", "netns", ns)
            _ip("-n", self.switch, "link", "set", port, "master", "br0")
            _ip("-n", self.switch, "link", "set", port, "up")
            _ip("-n", ns, "addr", "add", f"{self.address(host)}/24", "dev", "eth0")
            _ip("-n", ns, "link", "set", "eth0", "up")
        return self

    def port(self, host: str) -> str:
        return f"p-{host}"[:15]

    def shape(self, host: str, netem: list[str]) -> bool:
        """``tc netem`` on both ends of ``host``'s link (so both directions); False where the
        kernel has no netem (the reason is kept in :attr:`shaping`)."""
        for ns, dev in ((self.ns(host), "eth0"), (self.switch, self.port(host))):
            r = subprocess.run(["ip", "netns", "exec", ns, "tc", "qdisc", "add", "dev", dev, "root",
                                "netem", *netem], capture_output=True, text=True)
            if r.returncode != 0:
                self.shaping[host] = f"unshaped: tc netem {' '.join(netem)}: {r.stderr.strip()}"
                return False
        self.shaping[host] = f"netem {' '.join(netem)}"
        return True

    def cut(self, host: str) -> float:
        """Take ``host``'s link down at the switch; the wall time it happened."""
        _ip("-n", self.switch, "link", "set", self.port(host), "down")
        return time.time()

    def mend(self, host: str) -> float:
        _ip("-n", self.switch, "link", "set", self.port(host), "up")
        return time.time()

    def popen(self, host: str, argv: list[str], env: dict, log: Path) -> subprocess.Popen:
        out = open(log, "ab")
        try:
            proc = subprocess.Popen(["ip", "netns", "exec", self.ns(host), *argv], env=env,
                                    stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        finally:
            out.close()
        self.procs.append(proc)
        return proc

    def remove(self) -> None:
        for proc in reversed(self.procs):
            if proc.poll() is None:
                proc.terminate()
        for proc in reversed(self.procs):
            try:
                proc.wait(5)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for host in self.names:
            _ip("netns", "delete", self.ns(host), check=False)
        _ip("netns", "delete", self.switch, check=False)

    def left(self) -> list[str]:
        """Namespaces of ours still there (for the test that everything was removed)."""
        return [n for n in _ip("netns", "list", check=False).stdout.split() if n.startswith(self.prefix)]
