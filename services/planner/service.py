"""``python -m services.planner``: DO-MPPI on the bus.

Subscribes odom, scan, tracks and goal; every 1/rate_hz publishes cmd_vel, and local_plan (the
chosen trajectory, a few samples, the predicted obstacles, the status); publishes plan when the
reference path changes. Inputs older than their limits (odom 0.2 s, tracks and scan 0.5 s) give a
zero command, and local_plan's status says which input and how old; so do "no goal" and "goal
reached" (the event, logged once per goal). All the planning is in MPPIPlanner; this file only
moves messages.
"""

from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np

from dompi.msgs import CmdVel, Goal, LocalPlan, Odometry, Path, Scan, Tracks
from dompi.node import Node, run_service, service_parser
from dompi.planning import Footprint, Observation, Status
from dompi.deskew import deskew
from dompi.pose_history import PoseHistory

from .do_mppi import MPPIPlanner
from .params import PlannerParams
from .variants import NAMES, with_variant


GOAL_FRAMES = ("odom",)    # the frames a goal may be given in: the planner plans in odom


# statuses of a cycle that ran the optimizer: its result goes into local_plan
OPTIMIZER_RAN = (Status.OK, Status.EVADING, Status.ALL_SAMPLES_COLLIDE, Status.BLOCKED)

class CycleStats:
    """Cycle times since the warm-up: count, how many over the slow limit, p50/p99/max over
    the last 2000 (a minute and a half at 20 Hz), for ``dompi stats`` and the live bench."""

    def __init__(self, slow_ms: float, keep: int = 2000):
        self.slow_ms = slow_ms
        self.recent = np.zeros(keep)
        self.n = 0
        self.slow = 0
        self.max_ms = 0.0

    def add(self, ms: float) -> None:
        self.recent[self.n % len(self.recent)] = ms
        self.n += 1
        self.slow += ms > self.slow_ms
        self.max_ms = max(self.max_ms, ms)

    def counters(self) -> dict:
        window = self.recent[:min(self.n, len(self.recent))]
        p50, p99 = (np.percentile(window, [50, 99]) if self.n else (0.0, 0.0))
        return {"cycles": self.n, "slow_cycles": self.slow, "slow_cycle_ms": self.slow_ms,
                "cycle_p50_ms": round(float(p50), 2), "cycle_p99_ms": round(float(p99), 2),
                "cycle_max_ms": round(self.max_ms, 2)}


class PlannerService:
    def __init__(self, node: Node, params: PlannerParams, footprint: Footprint):
        self.node = node
        self.p = params.service
        params = with_variant(params, self.p.variant)
        self.planner = MPPIPlanner(params, dynamic=self.p.variant != "mppi", name=self.p.variant)
        self.planner.reset(np.random.default_rng())
        self.footprint = footprint
        self.odom: Odometry | None = None
        self.scan: Scan | None = None
        self.tracks: Tracks | None = None
        self.goal: Goal | None = None
        self.history = PoseHistory()
        self._deskewed = None     # (scan as received, de-skewed, its pose): once per scan
        self.published_path = None
        self._path_published_at = -1e9
        self.reached_logged = False
        self.refused: str | None = None
        self.goal_stamp = 0.0     # the last goal received, taken or refused: echoed in local_plan
        self._said: Status | None = None   # the status kind last logged
        if self.p.numba_threads:
            import numba
            numba.set_num_threads(min(self.p.numba_threads, numba.config.NUMBA_NUM_THREADS))
        self.warm_up()
        self.cycles = CycleStats(self.p.slow_cycle_ms)
        node.add_counters("planner", self.cycles.counters)
        node.subscribe("odom", Odometry, self.on_odom)
        node.subscribe("scan", Scan, self.on_scan, depth=2)
        node.subscribe("tracks", Tracks, self.on_tracks, depth=2)
        node.subscribe("goal", Goal, self.on_goal, depth=4)
        self.timer = node.timer(1.0 / self.p.rate_hz, self.step)
        self.alive: dict[str, bool] = {name: False for name in self.p.hold_without}
        for name in self.p.hold_without:
            node.watch_liveliness(name, lambda alive, name=name: self.on_alive(name, alive))

    def on_alive(self, name: str, alive: bool) -> None:
        self.alive[name] = alive
        self.node.log.info("%s is %s%s", name, "back" if alive else "gone",
                           "" if alive else ": holding (planner.service.hold_without)")

    def warm_up(self) -> None:
        t0 = time.perf_counter()
        self.planner.warm_up(self.footprint)
        self.node.log.info("warmed up in %.2f s", time.perf_counter() - t0)

    def on_odom(self, msg: Odometry) -> None:
        self.odom = msg
        self.history.add(msg.stamp, (msg.x, msg.y, msg.theta))

    def on_scan(self, msg: Scan) -> None:
        self.scan = msg
        if self.p.plan_on_perception and not self.planner.dynamic:
            self._plan_now()

    def on_tracks(self, msg: Tracks) -> None:
        self.tracks = msg
        if self.p.plan_on_perception and self.planner.dynamic:
            self._plan_now()

    def _plan_now(self) -> None:
        """Fresh perception is planned on at once, and the timer's next cycle moves a period on:
        scan-to-command latency is then the tracker plus one cycle, not up to a period more."""
        self.step()
        self.timer.next_due = time.monotonic() + self.timer.period_s

    def on_goal(self, msg: Goal) -> None:
        self.goal_stamp = msg.stamp
        if msg.frame_id not in GOAL_FRAMES:
            # taking it as odom would drive somewhere else than meant: refuse, and say so
            self.goal = None
            self.refused = Status.GOAL_REFUSED.says(
                f"frame {msg.frame_id!r} is not supported (goals are in {', '.join(GOAL_FRAMES)}; "
                "there is no map frame yet)")
            self.node.log.warning("%s", self.refused)
            return
        self.refused = None
        self.goal = msg
        self.reached_logged = False
        self.planner.reset(np.random.default_rng())
        self.node.log.info("new goal: x %.2f m, y %.2f m", msg.x, msg.y)

    def stale_reason(self, now: float) -> str | None:
        if self.goal is None:
            return self.refused or Status.IDLE.says("no goal")
        gone = [name for name, alive in self.alive.items() if not alive]
        if gone:
            return Status.WAITING.says(f"{', '.join(gone)} not alive (planner.service.hold_without)")
        checks = [("odom", self.odom, self.p.odom_timeout_s), ("scan", self.scan, self.p.scan_timeout_s)]
        if self.planner.dynamic:
            checks.append(("tracks", self.tracks, self.p.tracks_timeout_s))
        for name, msg, limit in checks:
            if msg is None:
                return f"{Status.WAITING.value} for {name}"
            age = now - msg.stamp
            if age > limit:
                return f"{Status.STALE.value} {name}: {age:.2f} s old (limit {limit:g} s)"
        return None

    def step(self) -> None:
        t0 = time.perf_counter()
        now = time.time()
        reason = self.stale_reason(now)
        if reason is not None:
            self.publish(0.0, 0.0, reason, t0)
            return
        o = self.odom
        if self._deskewed is None or self._deskewed[0] is not self.scan:
            self._deskewed = (self.scan, *deskew(self.scan, self.history))
        _, scan, scan_pose = self._deskewed
        obs = Observation(
            t=now, pose=np.array([o.x, o.y, o.theta]), velocity=np.array([o.v, o.w]),
            goal=self.goal, path=np.zeros((0, 3)), footprint=self.footprint, scan=scan,
            scan_pose=scan_pose, tracks=list(self.tracks.tracks) if self.tracks else [])
        cmd = self.planner.plan(obs)
        status = cmd.info.get("status", Status.OK.value)
        self.cycles.add(self.planner.last_cycle_ms)
        if self.planner.last_cycle_ms > self.p.slow_cycle_ms:
            last = self.planner.last
            parts = ", ".join(f"{k} {v:.1f}" for k, v in (getattr(last, "timing_ms", None) or {}).items())
            critics = sorted((getattr(last, "critic_ms", None) or {}).items(), key=lambda kv: -kv[1])[:2]
            if critics:
                parts += "; slowest critics " + ", ".join(f"{k} {v:.1f}" for k, v in critics)
            self.node.warn_throttled("slow-cycle", f"slow cycle: {self.planner.last_cycle_ms:.1f} ms "
                                                   f"(costmap {self.planner.last_costmap_ms:.1f}, {parts})")
        if Status.of(status) is Status.GOAL_REACHED:
            if not self.reached_logged:
                self.node.log.info("goal reached at x %.2f m, y %.2f m", o.x, o.y)
                self.reached_logged = True
        self.publish(cmd.v, cmd.w, status, t0)
        path = self.planner.path
        # on change, and once a second after: a viewer or tool that joins late still gets it
        if path is not None and (path is not self.published_path
                                 or time.monotonic() - self._path_published_at > 1.0):
            self.published_path = path
            self._path_published_at = time.monotonic()
            self.node.publish("plan", Path(poses=path.astype(np.float64)))

    def publish(self, v: float, w: float, status: str, t0: float) -> None:
        kind = Status.of(status)
        if kind is not self._said:
            # each change of kind once, so the log says when and why the robot stopped or turned
            self.node.log.info("status: %s", status)
            self._said = kind
        source = self.tracks if self.planner.dynamic else self.scan
        self.node.publish("cmd_vel", CmdVel(v=v, w=w, source_stamp=source.stamp if source else 0.0))
        # the optimizer's result belongs in local_plan only when this cycle ran the optimizer
        last = self.planner.last if kind in OPTIMIZER_RAN else None
        n = self.p.published_samples
        steps = self.planner.params.optimizer.steps
        self.node.publish("local_plan", LocalPlan(
            trajectory=last.optimal if last is not None else np.zeros((0, 3), np.float32),
            samples=last.samples[:n] if last is not None else np.zeros((0, steps, 3), np.float32),
            sample_costs=last.sample_costs[:n] if last is not None
            else np.zeros(0, np.float32),
            predictions=last.predictions if last is not None else np.zeros((0, steps, 2), np.float32),
            status=status[:256], cycle_ms=(time.perf_counter() - t0) * 1e3,
            goal_stamp=self.goal_stamp))


def main(argv: list[str] | None = None) -> int:
    parser = service_parser("python -m services.planner", "DO-MPPI local planner on the dompi bus.")
    parser.add_argument("--variant", choices=NAMES,
                        help="override planner.service.variant")
    args = parser.parse_args(argv)

    def adjust(params: PlannerParams) -> PlannerParams:
        if not args.variant:
            return params
        return dataclasses.replace(params, service=dataclasses.replace(params.service,
                                                                       variant=args.variant))

    def build(node: Node, params: PlannerParams) -> None:
        PlannerService(node, params, Footprint.of(node.config.footprint))

    return run_service("planner", "planner", PlannerParams, build, adjust, check_only=args.check_config)


if __name__ == "__main__":
    sys.exit(main())
