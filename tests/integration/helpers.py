"""Helper processes for the integration tests (`pub`, `sub`, `garbage`, `idle`, `cmd_pub`, ...).

Each is a real dompi process talking to the router named by DOMPI_ROUTER, as a service would.
"""

from __future__ import annotations

import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import zenoh  # noqa: E402

from dompi import keys  # noqa: E402
from dompi.node import Node  # noqa: E402
from dompi.tools.topics import type_for  # noqa: E402
from samples import digest, samples  # noqa: E402


def pub(period_s: str = "0.05") -> None:
    """Publish every sample message every period until SIGTERM."""
    node = Node("pub")
    msgs = samples()

    def send_all() -> None:
        for topic, msg in msgs.items():
            node.publish(topic, msg)

    node.timer(float(period_s), send_all)
    print("ready", flush=True)
    node.spin()


def hang_close() -> None:
    """Tick like `idle`, but a Zenoh close that never returns (after really closing), as a
    session stuck mid-reconnect makes it: SIGTERM must still end the process promptly."""
    import threading

    class HangingClose(Node):
        def _close_session(self, session, entities) -> None:
            super()._close_session(session, entities)
            threading.Event().wait()

    node = HangingClose("hang_close")
    node.timer(0.2, lambda: print("tick", flush=True))
    node.spin()


def deaf() -> None:
    """Tick like `idle`, but a Python signal handler that never gets to run, as when another
    thread clears the main thread's call to run it: SIGTERM must still end the process."""
    class Deaf(Node):
        def _on_signal(self, signum, _frame) -> None:
            pass

    node = Deaf("deaf")
    node.timer(0.2, lambda: print("tick", flush=True))
    node.spin()


def sub() -> None:
    """Print one JSON line per valid message received, on any sample topic."""
    node = Node("sub")
    for topic in samples():
        def on_msg(msg, topic=topic):
            print(json.dumps({"topic": topic, "type": type(msg).__name__, "seq": msg.seq,
                              "digest": digest(msg)}), flush=True)

        node.subscribe(topic, type_for(topic), on_msg)
    node.timer(0.2, lambda: print("alive", flush=True))
    node.spin()


def garbage(period_s: str = "0.01") -> None:
    """Publish random bytes, truncated messages and wrong types on every sample topic (raw Zenoh)."""
    rng = np.random.default_rng(3)
    cfg = Node("garbage").zenoh_config()
    valid = {t: m.encode() for t, m in samples().items()}
    with zenoh.open(cfg) as session:
        pubs = {t: session.declare_publisher(keys.key(t)) for t in valid}
        print("ready", flush=True)
        n = 0
        while True:
            for topic, p in pubs.items():
                kind = n % 3
                if kind == 0:
                    payload = rng.bytes(int(rng.integers(0, 300)))
                elif kind == 1:
                    payload = valid[topic][: int(rng.integers(0, len(valid[topic])))]
                else:  # a valid message of another type on this key
                    payload = valid["cmd_vel" if topic != "cmd_vel" else "odom"]
                p.put(payload)
            n += 1
            time.sleep(float(period_s))


def idle() -> None:
    """A node with nothing to do: used for connection and shutdown tests."""
    node = Node("idle")
    node.timer(0.1, lambda: print("tick", flush=True))
    node.spin()


def kinematic_base(odom_for_s: str = "1e9") -> None:
    """A unicycle that follows cmd_vel, publishing odom at 50 Hz (for ``odom_for_s`` seconds),
    and empty scans and tracks at 10 Hz: just enough world for a planner on the bus."""
    from dompi.msgs import CmdVel, Odometry, Scan, Tracks

    node = Node("kinematic_base")
    state = {"x": 0.0, "y": 0.0, "th": 0.0, "v": 0.0, "w": 0.0, "t0": time.monotonic(),
             "last": time.monotonic(), "n": 0}

    def on_cmd(msg) -> None:
        state["v"], state["w"] = msg.v, msg.w

    def tick() -> None:
        now = time.monotonic()
        dt, state["last"] = now - state["last"], now
        state["x"] += state["v"] * np.cos(state["th"]) * dt
        state["y"] += state["v"] * np.sin(state["th"]) * dt
        state["th"] += state["w"] * dt
        if now - state["t0"] < float(odom_for_s):
            node.publish("odom", Odometry(x=state["x"], y=state["y"], theta=state["th"],
                                          v=state["v"], w=state["w"]))
        state["n"] += 1
        if state["n"] % 5 == 0:
            node.publish("scan", Scan(ranges=np.full(800, np.inf, np.float32)))
            node.publish("tracks", Tracks())
            print(json.dumps({"x": state["x"], "y": state["y"], "v": state["v"]}), flush=True)

    node.subscribe("cmd_vel", CmdVel, on_cmd)
    node.timer(0.02, tick)
    node.spin()


def walker_scans(stale_every: str = "0", odom_after_s: str = "0") -> None:
    """A robot standing at the origin (odom at 50 Hz) watching a person walk by at 1 m/s; with
    ``stale_every`` N > 0, every Nth scan after one carries an older stamp (and every Nth + 1 the
    previous one's again): out of order and duplicated, as a restarted or buffering lidar sends.
    Odometry starts ``odom_after_s`` after the scans, as when the lidar is up before the base."""
    from dompi.msgs import Odometry, Scan

    node = Node("walker_scans")
    angles = -np.pi + 2 * np.pi / 800 * np.arange(800)
    dx, dy = np.cos(angles), np.sin(angles)
    state = {"n": 0, "t0": time.time()}

    def tick() -> None:
        if time.time() - state["t0"] >= float(odom_after_s):
            node.publish("odom", Odometry())
        state["n"] += 1
        if state["n"] % 5:
            return
        t = time.time() - state["t0"]
        cx, cy, r = 4.0, -2.0 + 1.0 * (t % 4.0), 0.3
        b = dx * cx + dy * cy
        disc = b * b - (cx * cx + cy * cy - r * r)
        rng = np.where(disc >= 0, b - np.sqrt(np.maximum(disc, 0)), np.inf)
        rng = np.where(rng > 0, rng, np.inf).astype(np.float32)
        k, every = state["n"] // 5, int(stale_every)
        stamp = time.time()
        if every and k > 1 and k % every == 0:
            stamp = state["last"] - 0.05
        elif every and k > 1 and k % every == 1:
            stamp = state["last"]
        else:
            state["last"] = stamp
        node.publish("scan", Scan(stamp=stamp, ranges=rng))
        if every and k > 1 and k % every in (0, 1):
            print(f"stale {k}", flush=True)

    node.timer(0.02, tick)
    node.spin()


def cmd_pub(v: str, w: str, duration_s: str = "1e9", name: str = "planner") -> None:
    """cmd_vel at 20 Hz for ``duration_s``, then silence (the process stays, like a hung planner);
    prints the wall time of the last publication. Named the planner by default: the bridge takes
    cmd_vel only while its source's token is alive."""
    from dompi.msgs import CmdVel

    node = Node(name)
    t0 = time.monotonic()
    state = {"done": False}

    def tick() -> None:
        if state["done"]:
            return
        if time.monotonic() - t0 >= float(duration_s):
            state["done"] = True
            print(f"stopped {state['last']:.6f}", flush=True)
            return
        node.publish("cmd_vel", CmdVel(v=float(v), w=float(w)))
        state["last"] = time.time()

    node.timer(0.05, tick)
    print("ready", flush=True)
    node.spin()


def slalom_driver(duration_s: str = "10", v: str = "0.8", w: str = "1.5", swing_s: str = "1.2") -> None:
    """As the planner (its name, so the bridge takes its commands): v forward while turning +w for
    swing_s/2, then -w and +w by turns for swing_s each, for ``duration_s``; then zero. Prints
    ``driving WALLTIME`` and ``stopped WALLTIME``."""
    from dompi.msgs import CmdVel

    node = Node("planner")
    state = {"t0": None, "stopped": False}

    def tick() -> None:
        now = time.time()
        if state["t0"] is None:
            state["t0"] = now
            print(f"driving {now:.6f}", flush=True)
        t = now - state["t0"]
        if t >= float(duration_s):
            node.publish("cmd_vel", CmdVel(v=0.0, w=0.0))
            if not state["stopped"]:
                state["stopped"] = True
                print(f"stopped {now:.6f}", flush=True)
            return
        phase = int((t + float(swing_s) / 2) // float(swing_s))
        node.publish("cmd_vel", CmdVel(v=float(v), w=float(w) if phase % 2 == 0 else -float(w)))

    node.timer(0.05, tick)
    node.spin()


def scan_pub(schedule: str) -> None:
    """Scans at 10 Hz following ``schedule``, phases ``kind:seconds`` joined by commas: ``room``
    (a 6 m round room, valid), ``zeros`` (every beam 0, below range_min), ``inf`` (no return at
    all), ``short`` (17 beams at the 800-beam increment). Prints ``phase KIND WALLTIME`` at each
    phase's first scan, then ``done {KIND: scans sent}``."""
    import math

    from dompi.msgs import Scan

    phases = [(k, float(s)) for k, s in (item.split(":") for item in schedule.split(","))]
    inc = 2 * math.pi / 800
    ranges = {"room": np.full(800, 6.0, np.float32), "zeros": np.zeros(800, np.float32),
              "inf": np.full(800, np.inf, np.float32), "short": np.full(17, 2.0, np.float32)}
    node = Node("scan_pub")
    state = {"i": 0, "t0": time.monotonic(), "announced": -1, "sent": {}}

    def tick() -> None:
        i = state["i"]
        if i >= len(phases):
            return
        kind, seconds = phases[i]
        if time.monotonic() - state["t0"] >= seconds:
            state["i"], state["t0"] = i + 1, time.monotonic()
            if i + 1 >= len(phases):
                print("done " + json.dumps(state["sent"]), flush=True)
            return
        state["sent"][kind] = state["sent"].get(kind, 0) + 1
        if state["announced"] != i:
            state["announced"] = i
            print(f"phase {kind} {time.time():.6f}", flush=True)
        node.publish("scan", Scan(stamp=time.time(), ranges=ranges[kind], angle_min=-math.pi,
                                  angle_increment=inc))

    node.timer(0.1, tick)
    print("ready", flush=True)
    node.spin()


def truth_watch() -> None:
    """Prints the ground truth as it arrives, one JSON line per sample (``t`` the sim's wall
    stamp, pose, velocity, collision), and each change of the planner's status (``status``)."""
    from dompi.msgs import LocalPlan, SimTruth

    node = Node("truth_watch")
    last = {"status": None}

    def on_truth(m: SimTruth) -> None:
        print(json.dumps({"t": m.stamp, "x": round(m.x, 3), "y": round(m.y, 3), "v": round(m.v, 3),
                          "w": round(m.w, 3), "c": bool(m.collision)}), flush=True)

    def on_plan(m: LocalPlan) -> None:
        if m.status != last["status"]:
            last["status"] = m.status
            print(json.dumps({"t": m.stamp, "status": m.status}), flush=True)

    node.subscribe("sim/truth", SimTruth, on_truth, depth=64)
    node.subscribe("local_plan", LocalPlan, on_plan, depth=8)
    print("ready", flush=True)
    node.spin()


def latency_watch() -> None:
    """Where it runs (the robot's host, beside the bridge): for the first cmd_vel planned from
    each scan (``source_stamp``, the scan's stamp; later cycles reuse it), one JSON line
    ``{"t": arrival, "lat": seconds}``: what ``dompi bench pipeline`` calls scan -> cmd_vel."""
    from dompi.msgs import CmdVel

    node = Node("latency_watch")
    last = {"stamp": 0.0}

    def on_cmd(m: CmdVel) -> None:
        if m.source_stamp > last["stamp"]:
            last["stamp"] = m.source_stamp
            t = node.arrival_time
            print(json.dumps({"t": t, "lat": t - m.source_stamp}), flush=True)

    node.subscribe("cmd_vel", CmdVel, on_cmd, depth=64)
    print("ready", flush=True)
    node.spin()


if __name__ == "__main__":
    role, *args = sys.argv[1:]
    {"pub": pub, "sub": sub, "garbage": garbage, "idle": idle, "hang_close": hang_close, "deaf": deaf,
     "kinematic_base": kinematic_base, "walker_scans": walker_scans, "cmd_pub": cmd_pub,
     "scan_pub": scan_pub, "slalom_driver": slalom_driver, "truth_watch": truth_watch,
     "latency_watch": latency_watch}[role](*args)
