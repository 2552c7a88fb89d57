"""Shared fixtures: a real zenoh router on a free loopback port, and helper processes."""

from __future__ import annotations

import os

# One numba thread per test process (and per process it starts): a parallel region waits for
# its slowest thread, so on a loaded 2-core machine a descheduled thread stalls every kernel and
# a lockstep test slows far beyond the load. With one, it slows in proportion to the load.
os.environ.setdefault("NUMBA_NUM_THREADS", "1")
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from dompi.router import RouterProcess

HELPERS = Path(__file__).parent / "integration" / "helpers.py"


@pytest.fixture(scope="session")
def router(tmp_path_factory):
    """One `dompi router` process for the whole session; yields its endpoint."""
    log = tmp_path_factory.mktemp("router") / "router.log"
    proc = RouterProcess(log_path=log).start()
    yield proc.endpoint
    proc.stop()


def bus_env(endpoint: str, robot: str) -> dict:
    env = dict(os.environ)
    # faulthandler: a process that will not end is sent SIGABRT, and says where it hung
    env.update(DOMPI_ROUTER=endpoint, DOMPI_ROBOT=robot, PYTHONUNBUFFERED="1",
               PYTHONFAULTHANDLER="1")
    return env



def wait_until(predicate, timeout: float = 10.0, interval: float = 0.02) -> bool:
    """Poll ``predicate`` until it holds or ``timeout`` passes; its last value."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return predicate()


class Proc:
    """A helper or CLI process whose stdout lines and stderr are collected in files."""

    def __init__(self, argv: list[str], env: dict, workdir: Path, name: str):
        self.name = name
        self.out_path = workdir / f"{name}.out"
        self.err_path = workdir / f"{name}.err"
        self._out = open(self.out_path, "wb")
        self._err = open(self.err_path, "wb")
        self.popen = subprocess.Popen(argv, env=env, stdout=self._out, stderr=self._err,
                                      stdin=subprocess.DEVNULL)

    def stdout(self) -> str:
        return self.out_path.read_text()

    def stderr(self) -> str:
        return self.err_path.read_text()

    def wait_for(self, text: str, timeout: float = 15.0, stream: str = "stdout") -> bool:
        deadline = time.monotonic() + timeout
        read = self.stdout if stream == "stdout" else self.stderr
        while time.monotonic() < deadline:
            if text in read():
                return True
            if self.popen.poll() is not None:
                return text in read()
            time.sleep(0.05)
        return False

    def terminate_timed(self, timeout: float = 5.0) -> float:
        """SIGTERM, then the seconds until the process was gone."""
        t0 = time.monotonic()
        self.popen.terminate()
        try:
            self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            self.popen.send_signal(signal.SIGABRT)      # faulthandler dumps every thread's stack
            try:
                self.popen.wait(3.0)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait()
            print(f"{self.name} did not end on SIGTERM; its stderr:\n{self.stderr()[-12000:]}",
                  file=sys.stderr)
            return float("inf")
        return time.monotonic() - t0

    def close(self) -> None:
        if self.popen.poll() is None:
            self.popen.kill()
            self.popen.wait()
        self._out.close()
        self._err.close()


@pytest.fixture
def spawn(router, tmp_path, request):
    """spawn(role_or_argv, *args, robot=...) starts a helper role or a `dompi` CLI command."""
    procs: list[Proc] = []
    robot = "t" + str(abs(hash(request.node.nodeid)) % 10**8)

    def start(*argv: str, cli: bool = False, endpoint: str | None = None) -> Proc:
        cmd = [sys.executable, "-m", "dompi", *argv] if cli else [sys.executable, str(HELPERS), *argv]
        name = f"{len(procs)}-{argv[0]}"
        p = Proc(cmd, bus_env(endpoint or router, robot), tmp_path, name)
        procs.append(p)
        return p

    start.robot = robot
    start.endpoint = router
    start.workdir = tmp_path
    yield start
    for p in procs:
        p.close()


@pytest.fixture
def chassis():
    """The simulated chassis (the firmware core behind SLCAN) on a free loopback port."""
    from sim.devices.chassis import SimulatedChassis

    c = SimulatedChassis()
    c.serve_tcp()
    c.start()
    yield c
    c.close()


def start_bridge(spawn, channel: str, name: str = "bridge", safety: bool = False) -> Proc:
    """The base bridge as a process on the CAN ``channel`` (slcan). On its own it has no lidar,
    so its safety layer is off unless asked for (tests/integration/test_safety_stack.py)."""
    env = bus_env(spawn.endpoint, spawn.robot)
    env.update(CAN_INTERFACE="slcan", CAN_CHANNEL=channel, DOMPI__NODE__LOG_THROTTLE_S="0.5",
               DOMPI__SAFETY__ENABLED="true" if safety else "false")
    return Proc([sys.executable, "-m", "services.base_bridge"], env, spawn.workdir, name)
