"""``python -m services.base_bridge``: cmd_vel in, CAN motion commands out at 50 Hz; chassis
feedback in, odom and base/state out. The link and the logic live in bus_link.py and bridge.py."""

from __future__ import annotations

import queue
import sys
import time
from collections import deque
from dataclasses import asdict
from pathlib import Path

import numpy as np

from dompi.msgs import SAFETY_LIMITING, CmdVel, Safety, Scan, Tracks
from dompi.node import Node, run_service, service_parser
from dompi.planning import Footprint
from dompi.safety import SafetyLayer, SafetyParams

from . import checkpoint
from .bridge import BaseBridge
from .bus_link import BusLink, bus_settings
from .params import BaseBridgeParams
from .protocol import fault_names


class BaseBridgeService:
    def __init__(self, node: Node, params: BaseBridgeParams):
        self.node = node
        self.p = params
        self.safety = self._safety_layer(node)
        self.bridge = BaseBridge(params, safety=self.safety)
        self._last_action = None
        self._next_safety = 0.0
        self._scan_latency: deque[float] = deque(maxlen=4096)   # scan arrival -> checked (and sent)
        self._opened = queue.SimpleQueue()
        self.link = BusLink(params.can, node.log, on_open=lambda: self._opened.put(True),
                            throttle_s=node.config.node.log_throttle_s,
                            on_frame=lambda: node.call_soon(self.drain_frames))
        self._last_link = None
        self._last_faults = 0
        self._next_state = 0.0
        self._resuming = False
        self._dropped_in_row = 0
        self._load_checkpoint()
        node.subscribe("cmd_vel", CmdVel, self.on_cmd_vel, depth=4)
        if self.safety is not None:
            node.subscribe("scan", Scan, self.on_scan, depth=2)
            if self.safety.p.tracks.enabled:
                node.subscribe("tracks", Tracks, self.on_tracks, depth=2)
            node.add_counters("safety", self.safety_counters)
        if params.cmd_source:
            node.watch_liveliness(params.cmd_source, self.on_source)
        node.timer(1.0 / params.command_rate_hz, self.on_period)
        node.add_counters("can", self.can_counters)
        node.on_close(self.close)
        self.link.start()

    @staticmethod
    def _safety_layer(node: Node) -> SafetyLayer | None:
        p = node.config.section("safety", SafetyParams)
        if not p.enabled:
            node.log.warning("safety layer OFF (safety.enabled is false): commands go to the "
                             "chassis as the planner sends them")
            return None
        layer = SafetyLayer(p, Footprint.of(node.config.footprint))
        layer.warm_up()
        node.log.info("safety layer on: braking %.1f m/s², latency %.2f s, margin %.2f m, scan "
                      "timeout %.2f s (%s)", p.brake_decel_mps2, layer.latency_s, p.margin_m,
                      p.scan_timeout_s, p.timeout_action)
        return layer

    def on_scan(self, msg: Scan) -> None:
        bad = self.safety.counters.bad_scans
        frame = self.bridge.on_scan(msg, time.monotonic())
        if self.safety.counters.bad_scans > bad:
            self.node.warn_throttled("bad scan", f"bad scan dropped: {self.safety.counters.last_bad}")
        if frame is not None and self.link.is_open:
            self._send(frame)
        self._scan_latency.append(time.time() - self.node.arrival_time)
        if frame is not None:
            self._report_safety(time.monotonic())

    def safety_counters(self) -> dict:
        c = asdict(self.safety.counters)
        lat = np.asarray(self._scan_latency) * 1e3
        if lat.size:
            c["scan_to_can_ms"] = {"n": int(lat.size), "p50": float(np.percentile(lat, 50)),
                                   "p99": float(np.percentile(lat, 99)), "max": float(lat.max())}
        return c

    def on_tracks(self, msg: Tracks) -> None:
        self.bridge.on_tracks(msg.tracks, msg.stamp)

    def _report_safety(self, now: float) -> None:
        """The layer's verdict on ``safety``: at once when it changes, else at the state rate."""
        d = self.bridge.decision
        if d is None or (d.action == self._last_action and now < self._next_safety):
            return
        if d.action != self._last_action:
            if d.limited or self._last_action in SAFETY_LIMITING:
                self.node.log.info("safety: %s%s", d.action, f" ({d.reason})" if d.reason else "")
            self._last_action = d.action
        self._next_safety = now + 1.0 / self.p.state_rate_hz
        v, w = d.requested
        triggers = self.safety.triggers(v, w, self.bridge.pose()) if d.action != "clear" else np.zeros((0, 2))
        age = time.time() - self.safety.scan_stamp
        self.node.publish("safety", Safety(
            action=d.action, reason=d.reason[:250], v_requested=v, w_requested=w, v=d.v, w=d.w,
            scan_age=min(age, 1e9) if np.isfinite(age) else -1.0,
            field=self.safety.field_outline(v, w).astype(np.float32),
            triggers=triggers[:64].astype(np.float32)))

    def _load_checkpoint(self) -> None:
        if not self.p.state_file:
            return
        path = Path(self.p.state_file)
        try:
            state = checkpoint.load(path, self.p.state_max_age_s)
        except checkpoint.CheckpointError as exc:
            self.node.log.warning("%s: starting at zero", exc)
            return
        if state is None:
            self.node.log.info("no recent odometry checkpoint at %s: starting at zero", path)
            return
        self.bridge.odometry.resume(state)
        self._resuming = True
        self.node.log.info("odometry checkpoint %s: x %.2f y %.2f theta %.2f", path,
                           state["x"], state["y"], state["theta"])

    def _save_checkpoint(self) -> None:
        state = self.bridge.odometry.checkpoint()
        if not self.p.state_file or state is None:
            return
        try:
            checkpoint.save(Path(self.p.state_file), state)
        except OSError as exc:
            self.node.warn_throttled("checkpoint", f"cannot write the odometry checkpoint {self.p.state_file}: {exc}")

    def on_source(self, alive: bool) -> None:
        if alive:
            self.bridge.source_found()
            self.node.log.info("%s is alive: taking its cmd_vel", self.p.cmd_source)
        else:
            self.bridge.source_lost()
            self.node.log.warning("%s is gone: commanding zero now", self.p.cmd_source)
            if self.link.is_open:
                self._send(self.bridge.command_frame(time.monotonic()))

    def on_cmd_vel(self, msg: CmdVel) -> None:
        if self.bridge.on_cmd_vel(msg.v, msg.w, time.monotonic()):
            self._dropped_in_row = 0
            return
        # One or two cross a start or a stop (the token and the commands are separate samples);
        # commands that keep coming with no source alive are someone else's, and said.
        self._dropped_in_row += 1
        if self._dropped_in_row > 5:
            self.node.warn_throttled("no source", f"cmd_vel dropped: {self.p.cmd_source} is not alive "
                                     f"({self.bridge.counters.cmd_without_source} so far)")

    def _send(self, frame) -> None:
        if self.link.send(frame):
            self.bridge.counters.tx_frames += 1
        self.bridge.counters.tx_errors = self.link.tx_errors

    def drain_frames(self) -> None:
        """Every received frame into the bridge; odom out the moment a travel frame arrives."""
        while True:
            try:
                msg, t = self.link.frames.get_nowait()
            except queue.Empty:
                return
            odom = self.bridge.on_frame(msg, t)
            if self._resuming and self.bridge.odometry.resumed:
                self.node.log.info("odometry: %s", self.bridge.odometry.resumed)
                self._resuming = False
            if odom is not None and self.node.connected:
                self.node.publish("odom", odom)

    def on_period(self) -> None:
        now = time.monotonic()
        while True:
            try:
                self._opened.get_nowait()
            except queue.Empty:
                break
            self.bridge.set_bus_open(True)
            for frame in self.bridge.startup_frames(now):
                self._send(frame)
        self.bridge.set_bus_open(self.link.is_open)
        self.drain_frames()
        if self.bridge.bus_needs_reopen():
            self.bridge.counters.bus_reopens += 1
            self.bridge.set_bus_open(False)
            self.link.request_reopen()
        if self.link.is_open:
            for frame in self.bridge.maintenance_frames(now):
                self._send(frame)
            self._send(self.bridge.command_frame(now))
            if self.safety is not None:
                self._report_safety(now)
        self._report(now)

    def _report(self, now: float) -> None:
        link = self.bridge.link(now)
        if link != self._last_link:
            if link == "ok":
                self.node.log.info("chassis link ok")
            elif self._last_link is not None:
                self.node.log.warning("chassis link %s%s", link,
                                      f" (no feedback for {self.p.feedback_timeout_s:g} s)" if link == "silent" else "")
        faults = self.bridge.system.fault_bits if self.bridge.system else 0
        if faults != self._last_faults:
            if faults:
                self.node.log.warning("chassis faults: %s", ", ".join(fault_names(faults)))
            else:
                self.node.log.info("chassis faults cleared")
            self._last_faults = faults
        if link != self._last_link or now >= self._next_state:
            self.node.publish("base/state", self.bridge.base_state(now))
            self._next_state = now + 1.0 / self.p.state_rate_hz
            self._save_checkpoint()
        self._last_link = link

    def can_counters(self) -> dict:
        c = asdict(self.bridge.counters)
        c.update(bus=self.link.describe, opens=self.link.opens, link_rx_errors=self.link.rx_errors,
                 odom_resets=self.bridge.odometry.resets)
        return c

    def close(self) -> None:
        now = time.monotonic()
        self.bridge.on_cmd_vel(0.0, 0.0, -1e9)  # stale: the parting command is zero
        self.link.stop([self.bridge.command_frame(now), self.bridge.protocol.control_mode_request("standby")])


def main(argv: list[str] | None = None) -> int:
    args = service_parser("python -m services.base_bridge",
                          "The chassis's CAN bridge and the safety layer on the dompi bus.").parse_args(argv)
    return run_service("base_bridge", "base_bridge", BaseBridgeParams, BaseBridgeService,
                       check=lambda p: bus_settings(p.can), check_only=args.check_config)


if __name__ == "__main__":
    sys.exit(main())
