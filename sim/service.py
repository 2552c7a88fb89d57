"""``python -m sim``: the world on the wall clock, with the devices the robot would have.

Serves the simulated chassis (the firmware core behind an SLCAN adapter) and the RPLIDAR
emulator on the endpoints in ``sim.service`` (``tcp:HOST:PORT`` or ``pty:PATH``), so the lidar and
base_bridge services run unchanged; steps the world at ``step_hz``; publishes ``sim/truth`` (in
odom) at ``truth_hz``. People start walking when the first goal arrives."""

from __future__ import annotations

import dataclasses
import json
import sys
import time

from dompi.errors import UserError
from dompi.msgs import Goal
from dompi.node import Node, run_service, service_parser

from .config import SimConfig
from .devices.chassis import SimulatedChassis
from .devices.rplidar import EmulatorParams, RplidarEmulator
from .devices.serial_endpoint import parse_tcp
from .encounters import load as load_scenario
from .realtime import OdomFrame, RealTimeWorld, WorldLidar


def serve(device, spec: str) -> str:
    kind, _, where = spec.partition(":")
    if kind == "tcp":
        return device.serve_tcp(*parse_tcp(where))
    if kind == "pty":
        return device.serve_pty(where)
    raise UserError(f"device endpoint {spec!r}: use tcp:127.0.0.1:PORT or pty:PATH")


class SimService:
    def __init__(self, node: Node, cfg: SimConfig):
        import numpy as np

        p = cfg.service
        self.node = node
        self.p = p
        if p.bridge_state_file:
            from pathlib import Path
            try:
                Path(p.bridge_state_file).unlink(missing_ok=True)
            except OSError as exc:
                node.log.warning("cannot remove the bridge's checkpoint %s: %s", p.bridge_state_file, exc)
            else:
                node.log.info("a new world: the bridge's checkpoint %s is gone", p.bridge_state_file)
        scenario = load_scenario(p.scenario)
        self.episode = scenario.draw(p.seed, p.run)
        self.chassis = SimulatedChassis(seed=p.seed)
        self.rt = RealTimeWorld(self.episode, cfg.robot, self.chassis, p.hold_until_goal)
        self.emulator = RplidarEmulator(WorldLidar(self.rt, cfg.lidar, p.seed),
                                        EmulatorParams(rate_hz=cfg.lidar.rate_hz,
                                                       range_min_m=cfg.lidar.range_min_m,
                                                       range_max_m=cfg.lidar.range_max_m),
                                        seed=p.seed)
        try:
            chassis_url = serve(self.chassis, p.chassis)
            lidar_url = serve(self.emulator, p.lidar)
        except OSError as exc:
            raise UserError(f"cannot serve the simulated devices: {exc}") from None
        self.chassis.start()
        node.log.info("scenario %s (seed %d, run %d): chassis on %s, RPLIDAR on %s", scenario.name, p.seed, p.run,
                      chassis_url, lidar_url)
        self._dt = 1.0 / p.step_hz
        self._truth_every = max(1, round(p.step_hz / p.truth_hz))
        self._n = 0
        self._collided = False
        node.subscribe("goal", Goal, self.on_goal, depth=4)
        node.timer(self._dt, self.step)
        node.add_counters("sim", self.counters)
        node.on_close(self.close)

    def on_goal(self, goal: Goal) -> None:
        if self.rt.held:
            self.rt.release()
            people = len(self.episode.pedestrians)
            self.node.log.info("goal received" + (f": {people} {'person starts' if people == 1 else 'people start'} "
                                                  "walking" if people else ""))

    def step(self) -> None:
        self.rt.step(self._dt)
        self._n += 1
        w = self.rt.world
        if w.collided and not self._collided:
            self._collided = True
            if w.contact_speed is None:
                self.node.log.warning("collision with %s at t %.2f s", w.collided_with, w.t)
            else:
                kind = w.contact_kind()
                self.node.log.warning("collision with %s at t %.2f s: %s, the robot moving at "
                                      "%+.2f m/s towards them", w.collided_with, w.t, kind,
                                      w.contact_speed)
        if self._n % self._truth_every == 0:
            self.node.publish("sim/truth", self.rt.truth(time.time()))

    def counters(self) -> dict:
        s = self.chassis.status()
        return {"sim_time_s": self.rt.world.t, "collisions": self.rt.collisions,
                "min_gap_m": self.rt.min_gap if self.rt.min_gap != float("inf") else None,
                "chassis_rx_malformed": s["rx_malformed"], "chassis_faults": s["faults"],
                "lidar_stream_bytes": self.emulator.counters["stream_bytes"]}

    def close(self) -> None:
        self.emulator.close()
        self.chassis.close()


def _check_scenario(cfg: SimConfig) -> None:
    """The scenario named must load (a missing file or a bad field is refused, not retried)."""
    load_scenario(cfg.service.scenario)


def describe(cfg: SimConfig) -> dict:
    """The episode this configuration runs, as a launcher needs it: the scenario's name, its goal
    in odom (the robot's start pose is odom's origin), the goal tolerance and time limit."""
    scenario = load_scenario(cfg.service.scenario)
    ep = scenario.draw(cfg.service.seed, cfg.service.run)
    x, y, theta = OdomFrame(ep.start).goal(ep.goal)
    return {"scenario": scenario.name, "goal": [x, y, theta], "goal_tolerance_m": ep.goal_tolerance_m,
            "timeout_s": ep.timeout_s, "people": len(ep.pedestrians)}


def main(argv: list[str] | None = None) -> int:
    ap = service_parser("python -m sim", __doc__.split("\n\n")[0])
    ap.add_argument("--scenario", help="override sim.service.scenario (a name or a YAML file)")
    ap.add_argument("--seed", type=int, help="override sim.service.seed")
    ap.add_argument("--run", type=int, help="override sim.service.run")
    args = ap.parse_args(argv)

    def adjust(cfg: SimConfig) -> SimConfig:
        changes = {k: v for k, v in (("scenario", args.scenario), ("seed", args.seed), ("run", args.run)) if v is not None}
        return dataclasses.replace(cfg, service=dataclasses.replace(cfg.service, **changes)) if changes else cfg

    if args.check_config:     # and say, on stdout, what it would run (dompi up reads it)
        return run_service("sim", "sim", SimConfig, SimService, adjust, check_only=True,
                           check=lambda cfg: print(json.dumps(describe(cfg)), flush=True))
    return run_service("sim", "sim", SimConfig, SimService, adjust, check=_check_scenario)


if __name__ == "__main__":
    sys.exit(main())
