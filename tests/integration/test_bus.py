"""Real processes over a real zenoh router: exchange, garbage, shutdown, unreachable router."""

from __future__ import annotations

import json
import time

import zenoh

from dompi.config import load
from dompi.node import Node
from dompi.router import RouterProcess, free_port
from dompi.tools.stats import query_stats
from samples import digest, samples


def received(proc) -> list[dict]:
    return [json.loads(line) for line in proc.stdout().splitlines() if line.startswith("{")]


def wait_until(predicate, timeout: float = 15.0, period: float = 0.05) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(period)
    return predicate()


def stats_of(spawn, service: str) -> dict:
    cfg = load()
    with Node("probe", cfg, robot=spawn.robot, router=spawn.endpoint) as node:
        stats = query_stats(node.session, spawn.robot, service, timeout_s=3.0)
    assert stats is not None, f"{service} did not answer a stats query"
    return stats


def test_two_processes_exchange_every_message_type(spawn):
    sub = spawn("sub")
    assert sub.wait_for("alive"), sub.stderr()
    pub = spawn("pub")
    expected = {topic: digest(msg) for topic, msg in samples().items()}
    assert wait_until(lambda: {r["topic"] for r in received(sub)} >= set(expected)), (
        f"missing topics: {set(expected) - {r['topic'] for r in received(sub)}}\n{sub.stderr()}"
    )
    for r in received(sub):
        assert r["digest"] == expected[r["topic"]], f"{r['topic']} arrived altered"
    seqs = [r["seq"] for r in received(sub) if r["topic"] == "odom"]
    assert seqs == sorted(seqs) and len(set(seqs)) == len(seqs), "seq must count up per topic"
    for p in (pub, sub):
        assert p.terminate_timed() < 2.0, "SIGTERM must end a node within 2 s"
        assert p.popen.returncode == 0
        assert "Traceback" not in p.stderr()


def test_garbage_on_the_same_keys_does_not_disturb_a_subscriber(spawn):
    sub = spawn("sub")
    assert sub.wait_for("alive")
    pub = spawn("pub")
    assert wait_until(lambda: len(received(sub)) > 20)
    before = stats_of(spawn, "sub")["subscriptions"]
    garbage = spawn("garbage")
    assert garbage.wait_for("ready")
    time.sleep(1.5)
    n_before = len(received(sub))
    time.sleep(1.0)
    assert len(received(sub)) > n_before + 20, "valid messages must keep arriving amid garbage"
    after = stats_of(spawn, "sub")["subscriptions"]
    for topic in samples():
        assert after[topic]["dropped_decode"] > before[topic]["dropped_decode"] + 10, (
            f"the drop counter of {topic} did not rise: {after[topic]}"
        )
        assert after[topic]["handler_errors"] == 0
    expected = {topic: digest(msg) for topic, msg in samples().items()}
    assert all(r["digest"] == expected[r["topic"]] for r in received(sub)), (
        "a garbage payload reached a handler"
    )
    assert sub.popen.poll() is None, "the subscriber died"
    assert "dropped a bad" in sub.stderr()
    assert sub.stderr().count("dropped a bad") < 60, "bad-payload warnings must be throttled"
    garbage.popen.kill()
    for p in (pub, sub):
        assert p.terminate_timed() < 2.0
        assert "Traceback" not in p.stderr()


def test_unreachable_router_is_one_readable_line_and_a_retry(spawn, tmp_path):
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    node = spawn("idle", endpoint=endpoint)
    assert node.wait_for("cannot reach the zenoh router", stream="stderr")
    time.sleep(1.5)
    err = node.stderr()
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if "cannot reach" in line]
    assert len(lines) == 1, f"retries must not repeat the warning every attempt:\n{err}"
    assert endpoint in lines[0] and "retrying every 1 s" in lines[0]
    with RouterProcess(port=port):
        assert node.wait_for("tick", timeout=10.0), node.stderr()
        assert "connected to" in node.stderr()
        assert node.terminate_timed() < 2.0


def test_sigterm_while_retrying_ends_the_process_quickly(spawn):
    node = spawn("idle", endpoint=f"tcp/127.0.0.1:{free_port()}")
    assert node.wait_for("cannot reach", stream="stderr")
    assert node.terminate_timed() < 2.0
    assert node.popen.returncode == 0
    assert "Traceback" not in node.stderr()


def test_sigterm_ends_a_node_whose_zenoh_close_hangs(spawn):
    node = spawn("hang_close")
    assert node.wait_for("tick")
    assert node.terminate_timed() < 2.0
    assert node.popen.returncode == 0
    err = node.stderr()
    assert "zenoh session did not close within 1 s" in err
    assert "Traceback" not in err


def test_sigterm_ends_a_node_whose_python_signal_handler_never_runs(spawn):
    # the wakeup fd, written by CPython's C handler on whichever thread took the signal, stops
    # the node without the main thread's handler (without it this node never ends: inf)
    node = spawn("deaf")
    assert node.wait_for("tick")
    assert node.terminate_timed() < 2.0
    assert node.popen.returncode == 0
    assert "Traceback" not in node.stderr()


def test_router_process_stops_on_sigterm(tmp_path):
    router = RouterProcess(log_path=tmp_path / "r.log").start()
    t0 = time.monotonic()
    assert router.stop() == 0
    assert time.monotonic() - t0 < 2.0
    assert "listening on" in (tmp_path / "r.log").read_text()


def test_subscriber_resumes_after_the_router_restarts(spawn, tmp_path):
    port = free_port()
    router = RouterProcess(port=port, log_path=tmp_path / "r.log").start()
    endpoint = router.endpoint
    try:
        sub = spawn("sub", endpoint=endpoint)
        pub = spawn("pub", endpoint=endpoint)
        assert wait_until(lambda: len(received(sub)) > 10)
        router.stop()
        time.sleep(0.5)
        n = len(received(sub))
        router = RouterProcess(port=port, log_path=tmp_path / "r.log").start()
        assert wait_until(lambda: len(received(sub)) > n + 10, timeout=10.0), (
            "messages did not resume after the router came back"
        )
        assert pub.popen.poll() is None and sub.popen.poll() is None
    finally:
        router.stop()


def test_liveliness_token_tracks_the_node(spawn):
    cfg = load()
    with Node("watcher", cfg, robot=spawn.robot, router=spawn.endpoint) as watcher:
        events = []
        key = f"dompi/{spawn.robot}/health/idle"
        listener = watcher.session.liveliness().declare_subscriber(
            key, lambda s: events.append(s.kind), history=True)
        node = spawn("idle")
        assert wait_until(lambda: zenoh.SampleKind.PUT in events), "no liveliness token appeared"
        node.terminate_timed()
        assert wait_until(lambda: zenoh.SampleKind.DELETE in events), "the token outlived the node"
        listener.undeclare()


def test_free_ports_lie_outside_the_range_outgoing_connections_take_theirs():
    """A device port picked for the sim must not be one the kernel may hand a service dialling
    the router as its local port before the sim binds it (CI saw "address already in use")."""
    lo, hi = (int(v) for v in open("/proc/sys/net/ipv4/ip_local_port_range").read().split())
    ports = [free_port() for _ in range(50)]
    assert not [p for p in ports if lo <= p <= hi], ports
    assert len(set(ports)) == len(ports), "a process never gets one port twice"
