"""``dompi bench bus``: one hop between two processes through a real zenoh router.

The sender stamps each message with ``time.time()`` just before encoding; the receiver, a second
process running a normal :class:`~dompi.node.Node`, takes ``time.time()`` in its handler, after the
payload crossed the router, was queued, decoded and dispatched. So a "hop" is what a service sees:
encode + Zenoh client → router → client + node queue + decode. Both processes read the same
system clock. Two payloads: a scan (800 float32 ranges and intensities, ~6.5 kB) and a CmdVel,
sent as the lidar and the planner would (on robot ``bench``).

``--secure`` runs it twice, over plain TCP and over the secure profile (mutual TLS and the
router's access control, with a throwaway site CA), and reports them side by side.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ..msgs import CmdVel, Scan
from ..node import Node
from ..router import RouterProcess

KINDS = {"scan": Scan, "cmd_vel": CmdVel}


def make_message(kind: str, rng: np.random.Generator):
    if kind == "scan":
        return Scan(ranges=rng.uniform(0.15, 12.0, 800).astype(np.float32),
                    intensities=rng.uniform(0, 63, 800).astype(np.float32))
    return CmdVel(v=0.5, w=0.1)


def summarise(latencies_s: np.ndarray, sent: int) -> dict:
    ms = latencies_s * 1e3
    if ms.size == 0:
        return {"count": 0, "sent": sent, "lost": sent}
    return {
        "count": int(ms.size),
        "sent": sent,
        "lost": sent - int(ms.size),
        "mean_ms": float(ms.mean()),
        "p50_ms": float(np.percentile(ms, 50)),
        "p90_ms": float(np.percentile(ms, 90)),
        "p99_ms": float(np.percentile(ms, 99)),
        "max_ms": float(ms.max()),
    }


# ----------------------------------------------------------------------------- receiver process


def receiver_main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="dompi.bench.bus receiver")
    p.add_argument("--router", required=True)
    p.add_argument("--robot", default="bench")
    p.add_argument("--count", type=int, required=True)
    p.add_argument("--warmup", type=int, required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--timeout", type=float, default=60.0)
    args = p.parse_args(argv)
    node = Node("bench_rx", robot=args.robot, router=args.router)
    got: dict[str, list[float]] = {k: [] for k in KINDS}
    transport: dict[str, list[float]] = {k: [] for k in KINDS}
    total = args.count + args.warmup

    last_arrival = {"t": None}

    for kind, cls in KINDS.items():
        def on_msg(msg, kind=kind):
            if msg.seq >= args.warmup:
                got[kind].append(time.time() - msg.stamp)
                transport[kind].append(node.arrival_time - msg.stamp)
            last_arrival["t"] = time.monotonic()
            if msg.seq == total - 1 and kind == "cmd_vel":
                node.stop()  # the sender sends scans first, then cmd_vel

        node.subscribe(kind, cls, on_msg, depth=4096)
    deadline = time.monotonic() + args.timeout

    def give_up_when_silent() -> None:
        # The last sample may be lost; then stop 2 s after the stream went quiet.
        now = time.monotonic()
        if now > deadline or (last_arrival["t"] is not None and now - last_arrival["t"] > 2.0):
            node.stop()

    node.timer(0.5, give_up_when_silent)
    node.spin()
    counters = node.counters()["subscriptions"]
    Path(args.out).write_text(json.dumps({"latency_s": got, "transport_s": transport,
                                          "counters": counters}))
    return 0


# ----------------------------------------------------------------------------- orchestrator


def run_bench(count: int = 2000, rate_hz: float = 500.0, warmup: int = 200,
              router: str | None = None, log=print, secure: bool = False) -> dict:
    """Start a router (unless given) and a receiver process, send, and return the summary.
    ``secure``: the router and both ends over mutual TLS with access control."""
    own_router = None
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ)
        env.pop("DOMPI_CERTS", None)
        if secure:
            from .. import certs
            certs.site(Path(tmp) / "certs", ["bench"])
            env["DOMPI_CERTS"] = str(Path(tmp) / "certs")
            own_router = RouterProcess(log_path=Path(tmp) / "router.log", certs=env["DOMPI_CERTS"],
                                       robots=["bench"]).start()
        elif router is None:
            own_router = RouterProcess().start()
        router = own_router.endpoint if own_router else router
        out = Path(tmp) / "rx.json"
        receiver = subprocess.Popen(
            [sys.executable, "-m", "dompi.bench.bus", "receiver", "--router", router,
             "--count", str(count), "--warmup", str(warmup), "--out", str(out)],
            stdin=subprocess.DEVNULL, env=env,
        )
        try:
            sent = _send(router, count, warmup, rate_hz, log, env)
            receiver.wait(timeout=30)
        finally:
            if receiver.poll() is None:
                receiver.terminate()
                receiver.wait(5)
            if own_router:
                own_router.stop()
        data = json.loads(out.read_text()) if out.exists() else {
            "latency_s": {}, "transport_s": {}, "counters": {}}
    result = {}
    for kind in KINDS:
        result[kind] = summarise(np.asarray(data["latency_s"].get(kind, [])), sent)
        # The same messages timed at the Zenoh callback: the transport's share of the hop.
        result[kind]["transport"] = summarise(np.asarray(data["transport_s"].get(kind, [])), sent)
    result["latency_ms"] = {k: [1e3 * v for v in data["latency_s"].get(k, [])] for k in KINDS}
    result["setup"] = {
        "messages_per_kind": count, "warmup": warmup, "rate_hz": rate_hz, "router": router,
        "scan_payload_bytes": len(make_message("scan", np.random.default_rng(0)).encode()),
        "cmd_vel_payload_bytes": len(make_message("cmd_vel", None).encode()),
        "receiver_counters": data["counters"],
    }
    result["machine"] = machine_info()
    return result


def _send(router: str, count: int, warmup: int, rate_hz: float, log, env: dict) -> int:
    """Scans as the lidar, commands as the planner: the names the access rules know. ``env``
    is the receiver's environment (secure or not), read as its config is."""
    import contextlib

    from ..config import load

    rng = np.random.default_rng(1)
    period = 1.0 / rate_hz
    cfg = load(env=env)
    with contextlib.ExitStack() as stack:
        nodes = {"scan": stack.enter_context(Node("lidar", cfg, robot="bench", router=router)),
                 "cmd_vel": stack.enter_context(Node("planner", cfg, robot="bench", router=router))}
        for kind in KINDS:
            pub = nodes[kind].publisher(kind)
            deadline = time.monotonic() + 20.0
            while not pub.matching_status.matching:
                if time.monotonic() > deadline:
                    raise RuntimeError("the bench receiver never subscribed")
                time.sleep(0.01)
        time.sleep(0.2)  # let every route settle before the first timed sample
        for kind in KINDS:
            log(f"sending {warmup} + {count} {kind} messages at {rate_hz:g} Hz")
            msg = make_message(kind, rng)
            next_t = time.perf_counter()
            for _ in range(warmup + count):
                msg.stamp = time.time()
                nodes[kind].publish(kind, msg)
                next_t += period
                delay = next_t - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)  # sleep, never spin: a spinning sender steals a core
            time.sleep(0.2)
    return count


def machine_info() -> dict:
    load1 = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    return {"cpu_count": os.cpu_count(), "platform": platform.platform(),
            "python": platform.python_version(), "load_avg_1min": load1}


def _row(cells: list[str], r: dict) -> str:
    """A table row: its leading cells, then p50/p90/p99/max (dashes when nothing arrived)."""
    stats = [f"{r[k]:.3f}" for k in ("p50_ms", "p90_ms", "p99_ms", "max_ms")] if r["count"] else ["-"] * 4
    return "| " + " | ".join([*cells, *stats]) + " |"


def format_table(result: dict) -> str:
    rows = ["| message | timed at | sent | received | p50 ms | p90 ms | p99 ms | max ms |",
            "|---|---|---|---|---|---|---|---|"]
    for kind in KINDS:
        for where, r in (("handler", result[kind]), ("zenoh callback", result[kind]["transport"])):
            rows.append(_row([kind, where, str(r["sent"]), str(r["count"])], r))
    return "\n".join(rows)


def format_versus(tcp: dict, tls: dict) -> str:
    rows = ["| message | link | received | p50 ms | p90 ms | p99 ms | max ms |", "|---|---|---|---|---|---|---|"]
    for kind in KINDS:
        for name, r in (("tcp", tcp[kind]), ("tls + access control", tls[kind])):
            rows.append(_row([kind, name, f"{r['count']}/{r['sent']}" if r["count"] else "0"], r))
    return "\n".join(rows)


def run(args) -> int:
    say = lambda s: print(s, file=sys.stderr)   # noqa: E731
    if getattr(args, "secure", False):
        if args.router:
            raise SystemExit("dompi bench bus: --secure starts its own routers; drop --router")
        tcp = run_bench(count=args.count, rate_hz=args.rate, warmup=args.warmup, log=say)
        tls = run_bench(count=args.count, rate_hz=args.rate, warmup=args.warmup, log=say, secure=True)
        print(format_versus(tcp, tls))
        result = {"tcp": tcp, "tls": tls, "machine": tls["machine"]}
    else:
        result = run_bench(count=args.count, rate_hz=args.rate, warmup=args.warmup, router=args.router,
                           log=say)
        print(format_table(result))
    print(f"machine: {result['machine']['cpu_count']} cores, load {result['machine']['load_avg_1min']}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        drop = lambda r: {k: v for k, v in r.items() if k != "latency_ms"}   # noqa: E731
        summary = {"tcp": drop(result["tcp"]), "tls": drop(result["tls"]), "machine": result["machine"]} \
            if "tls" in result else drop(result)
        Path(args.json).write_text(json.dumps(summary, indent=2))
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "receiver":
        sys.exit(receiver_main(sys.argv[2:]))
    print("usage: dompi bench bus [--json FILE] (this module's own entry is for the receiver)",
          file=sys.stderr)
    sys.exit(2)
