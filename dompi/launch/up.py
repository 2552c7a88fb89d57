"""``dompi up``: the router and every service as its own process, as users run them.

``--sim`` adds the real-time sim, which serves the emulated RPLIDAR and the simulated chassis on
loopback ports that the lidar and base_bridge services are pointed at; ``--hardware`` runs the
services on the devices in config/params.yaml. The launcher prefixes each child's log lines with
its name, restarts a child that dies, watches their liveliness, shows a one-line status, sends the
scenario's goal once the stack is ready (again if the planner lost it), and ends with an outcome
summary: exit 0 only when the goal was reached without a collision."""

from __future__ import annotations

import json
import logging
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, fields
from pathlib import Path

from .. import stack as stack_description
from ..config import load
from ..errors import UserError
from ..node import Node
from ..router import free_port
from .children import Child, child_env, say, show_status
from .goals import Goals
from .monitor import Monitor

# The planner stops on its odometry; the ground truth may be off by the odometry's drift.

HARDWARE_GOAL_TIMEOUT_S = 120.0   # a --goal without a scenario: give up after 3 × this + 60 s


@dataclass(frozen=True)
class UpOptions:
    """What `dompi up` was asked for: its command line, checked, as one typed value (the
    pipeline bench and tests build it directly)."""

    hardware: bool = False              # the robot's devices; else the simulator stands in
    scenario: str | None = None         # sim: a name or a file (default sim.service.scenario)
    seed: int | None = None
    run: int | None = None
    rerun: str | None = None            # record to this .rrd
    rerun_spawn: bool = False           # show in a viewer
    goal: tuple[float, ...] | None = None   # X Y [THETA] in odom, instead of the scenario's
    tolerance: float = 0.25             # of --goal, m
    until_goal: bool = False
    timeout: float | None = None        # s; default: the scenario's limit × 3 + 60
    port: int | None = None             # router port; 0: a free one; None: zenoh.router's
    secure: bool = False
    certs: str | None = None            # with secure: a `dompi certs` directory
    robot: str | None = None
    run_dir: str | None = None
    json: str | None = None             # the outcome here too
    quiet: bool = False                 # do not echo the services' logs

    def __post_init__(self):
        if self.goal is not None and len(self.goal) not in (2, 3):
            raise UserError("--goal takes X Y or X Y THETA (metres, radians, in odom)")
        if self.certs and not self.secure:
            raise UserError("--certs is for the secure profile: give --secure too")

    @classmethod
    def from_args(cls, args) -> "UpOptions":
        """From `dompi up`'s parsed command line (every option of the parser is a field)."""
        if getattr(args, "hardware", False) and getattr(args, "sim", False):
            raise UserError("choose --sim or --hardware, not both")
        given = {f.name: getattr(args, f.name) for f in fields(cls)}
        if given.get("goal") is not None:
            given["goal"] = tuple(float(v) for v in given["goal"])
        return cls(**given)


def _py(*args: str) -> list[str]:
    return [sys.executable, *args]


class Stack:
    def __init__(self, opts: UpOptions):
        self.opts = opts
        self.spec = stack_description.load()
        self.cfg = load()
        self.robot = opts.robot or self.cfg.robot
        self.run_dir = Path(opts.run_dir or tempfile.mkdtemp(prefix="dompi-up-"))
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.log_dir = self.run_dir / "logs"
        port = opts.port if opts.port is not None else int(self.cfg.zenoh.router.rsplit(":", 1)[1])
        self.router_port = port or free_port()
        self.certs = None
        if opts.secure:
            self.certs = self._certs(opts.certs)
            self.endpoint = f"tls/localhost:{self.router_port}"
        else:
            self.endpoint = f"tcp/127.0.0.1:{self.router_port}"
        self.children: dict[str, Child] = {}
        self.goal = None                 # (x, y, theta, tolerance) in odom
        self.timeout_s = 0.0
        self.scenario_name = ""
        self._build()

    # ------------------------------------------------------------------ what runs

    def _certs(self, given: str | None) -> Path:
        """The secure profile's certificates: the given directory (it must hold this robot's),
        else a fresh site made in the run directory (a CA that lives as long as the run)."""
        from .. import certs
        directory = Path(given) if given else self.run_dir / "certs"
        if not given:
            certs.site(directory, [self.robot])
        missing = [n for n in ["ca", "operator", "viz",
                               *(certs.subject_name(s, self.robot) for s in certs.ROBOT_SERVICES)]
                   if not certs.pair(directory, n).cert.exists()]
        if missing:
            raise UserError(f"--certs {directory}: no certificate for {', '.join(missing)} "
                            f"(make them with `dompi certs --dir {directory} --robot {self.robot}`)")
        directory = directory.resolve()
        self.cfg = load(env={**os.environ, "DOMPI_CERTS": str(directory)})   # up's own node's
        return directory

    def _env(self, **extra) -> dict:
        env = child_env(None, DOMPI_ROUTER=self.endpoint, DOMPI_ROBOT=self.robot, **extra)
        if self.certs is None:
            env.pop("DOMPI_CERTS", None)
        else:
            env["DOMPI_CERTS"] = str(self.certs)
        return env

    def _add(self, name: str, argv: list[str], **env) -> None:
        self.children[name] = Child(name, argv, self._env(**env), self.log_dir, echo=not self.opts.quiet)

    def _build(self) -> None:
        """The router, then the profile's services from the stack's description
        (config/stack.yaml), each with the environment the description gives it here."""
        o = self.opts
        secure = ["--certs", str(self.certs), "--robot", self.robot] if self.certs else []
        self._add("router", _py("-m", "dompi", "router", "--listen", self.endpoint, *secure))
        profile = "hardware" if o.hardware else "sim"
        values = {"state_dir": str(self.run_dir)}
        if profile == "sim":
            values.update(chassis_port=free_port(), lidar_port=free_port())
        # the episode (scenario, seed, run) is the sim's to draw: it says which on
        # --check-config (check_configs), and the goal and time limit come from there
        extra = {"sim": [*(["--scenario", o.scenario] if o.scenario else []),
                         *(["--seed", str(o.seed)] if o.seed is not None else []),
                         *(["--run", str(o.run)] if o.run is not None else [])]}
        wanted = {s.name for s in self.spec.in_profile(profile)}
        if o.rerun or o.rerun_spawn:       # the view runs when asked for
            wanted.add("viz")
            extra["viz"] = ["--spawn"] if o.rerun_spawn else ["--save", str(Path(o.rerun).resolve())]
        for service in self.spec.services.values():
            if service.name in wanted:
                self._add(service.name, _py("-m", service.module, *extra.get(service.name, [])),
                          **service.environment(profile, **values))
        if o.goal:
            theta = o.goal[2] if len(o.goal) > 2 else None
            self.goal = (float(o.goal[0]), float(o.goal[1]), theta, o.tolerance)
            if o.hardware:                   # no scenario to take a time limit from
                self.timeout_s = HARDWARE_GOAL_TIMEOUT_S

    @property
    def services(self) -> list[str]:
        return [n for n in self.spec.services if n in self.children]

    def write_state(self) -> None:
        state = {"router": self.endpoint, "robot": self.robot, "run_dir": str(self.run_dir),
                 "pids": {n: c.pid for n, c in self.children.items()},
                 "restarts": {n: c.restarts for n, c in self.children.items()}}
        (self.run_dir / "up.json").write_text(json.dumps(state, indent=2))

    # ------------------------------------------------------------------ lifecycle

    def start(self) -> None:
        import socket
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
            # REUSEADDR: the last run's TIME_WAIT connections do not count, a listener does
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            try:
                probe.bind(("127.0.0.1", self.router_port))
            except OSError:
                raise UserError(f"port {self.router_port} is taken (another router, or another dompi up?): "
                                "stop it, or give --port 0 for a free one") from None
        self.check_configs()
        router = self.children["router"]
        router.start()
        deadline = time.monotonic() + 15.0
        while True:
            try:
                if self.certs:      # a bare TCP probe would be a refused TLS client in its log
                    log = (self.log_dir / "router.log").read_text(errors="replace")
                    if "listening on" not in log:
                        raise OSError("not yet")
                    break
                with socket.create_connection(("127.0.0.1", self.router_port), timeout=0.2):
                    break
            except OSError:
                if router.proc.poll() is not None or time.monotonic() > deadline:
                    raise UserError(f"the router could not listen on {self.endpoint} "
                                    f"(see {self.log_dir / 'router.log'}); is another one running? try --port 0")
                time.sleep(0.05)
        if not self.opts.hardware:
            # a run directory used again: the last run's checkpoint has the robot where that run
            # left it, but a new simulated world starts it at the scenario's start (the file is
            # for a bridge restarted during this run)
            (self.run_dir / "odom.json").unlink(missing_ok=True)
        for name in self.services:
            self.children[name].start()
        self.write_state()

    def check_configs(self) -> None:
        """Every service checks its configuration (``--check-config``, its own environment)
        before anything starts: one refusal stops the stack unstarted, naming the service and
        its line, instead of a half-started stack and a restart loop."""
        checks = {name: subprocess.Popen(self.children[name].argv + ["--check-config"],
                                         env=self.children[name].env, stdin=subprocess.DEVNULL,
                                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                  for name in self.services}
        refused = []
        for name, proc in checks.items():
            try:
                out, err = proc.communicate(timeout=120)
            except subprocess.TimeoutExpired:
                proc.kill()
                out, err = "", "its configuration check did not finish in 120 s"
            if name == "sim" and proc.returncode == 0:
                self._take_episode(out)
            if proc.returncode != 0:
                lines = [ln for ln in (err or "").strip().splitlines() if ln.strip()]
                last = re.sub(r"^\[[\w.]+\]\s+(ERROR|CRITICAL)\s+", "", lines[-1]) if lines else \
                    f"exit {proc.returncode}"
                refused.append(f"{name}: {last}")
        if refused:
            raise UserError("refused to start, a configuration is bad:\n  " + "\n  ".join(refused))

    def _take_episode(self, out: str) -> None:
        """The sim's account of its episode (``python -m sim --check-config``): the goal in odom
        and the time limit, unless --goal gave them."""
        try:
            ep = json.loads(out.strip().splitlines()[-1])
        except (ValueError, IndexError):
            raise UserError(f"the sim's configuration check said no episode: {out.strip()[-200:]!r}") from None
        self.scenario_name = ep["scenario"]
        self.timeout_s = ep["timeout_s"]
        if not self.opts.goal:
            x, y, theta = ep["goal"]
            self.goal = (x, y, theta, ep["goal_tolerance_m"])

    def supervise(self, stopping: bool) -> None:
        now = time.monotonic()
        changed = False
        for child in self.children.values():
            line = child.check(now, stopping)
            if line:
                say(f"{'up':<11}| {line}")
                changed = True
        if changed:
            self.write_state()

    def stop(self) -> None:
        for name in self.spec.stop_order:
            if name in self.children:
                self.children[name].stop()
        self.children["router"].stop()


def _planner_cycles(node, stack) -> dict | None:
    """The planner's cycle-time counters, asked for before the stack stops."""
    if "planner" not in stack.children:
        return None
    try:
        from ..tools.stats import query_stats
        stats = query_stats(node.session, stack.robot, "planner") or {}
    except Exception:       # a planner already gone has no stats; the outcome says None
        return None
    return stats.get("planner")


def _save_trail(path: Path, seen) -> None:
    """The ground truth as the run went (sim only), for benches and figures; beside it
    (tracks.npz) the tracks as they arrived, on the sim's clock, for ``dompi bench replay``."""
    if not seen.trail:
        return
    import numpy as np
    people = seen.people
    same = len({p.shape for p in people}) == 1
    np.savez_compressed(path, trail=np.array(seen.trail, float),
                        people=np.stack(people) if same else np.zeros((0, 0, 5)))
    tracks = list(seen.tracks)
    if tracks and len(seen.trail_at) >= 2:
        from .monitor import TRACK_COLUMNS
        at = np.array([a for a, _ in tracks])
        sim_t = np.interp(at, np.array(seen.trail_at), np.array(seen.trail, float)[:, 0])
        np.savez_compressed(path.with_name("tracks.npz"), sim_time=sim_t,
                            counts=np.array([len(r) for _, r in tracks]),
                            rows=np.concatenate([r for _, r in tracks]),
                            columns=np.array(TRACK_COLUMNS))


def run(args) -> int:
    return up(UpOptions.from_args(args))


def up(args: UpOptions) -> int:
    stack = Stack(args)
    say(f"{'up':<11}| run directory {stack.run_dir} (logs, up.json, outcome.json); router {stack.endpoint}")
    stop = {"flag": False}

    def on_signal(signum, _frame):
        if stop["flag"]:
            return
        stop["flag"] = True
        say(f"{'up':<11}| {signal.Signals(signum).name}: stopping everything")

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    try:
        stack.start()
    except UserError:
        stack.stop()
        if not args.run_dir:           # ours, and nothing ran: leave no empty directory behind
            shutil.rmtree(stack.run_dir, ignore_errors=True)
        raise
    node = Node("up", stack.cfg, robot=stack.robot, router=stack.endpoint)
    if not os.environ.get("DOMPI_LOG"):      # up speaks in its own lines (say); no "[up] INFO"
        logging.getLogger("up").setLevel(logging.WARNING)
    fp = stack.cfg.footprint
    monitor = Monitor(node, stack.services, (fp.length_m, fp.width_m))
    node.start()

    t0 = time.monotonic()
    # a viewer open (--rerun-spawn) runs until Ctrl-C unless told to stop at the goal or a time
    watching = args.rerun_spawn and not args.until_goal
    timeout = args.timeout if args.timeout else (stack.timeout_s * 3 + 60 if stack.goal and not watching else None)
    goals = Goals(stack.goal, "--goal" if args.goal else "scenario")
    next_status = t0
    tty = sys.stdout.isatty()
    reason = "stopped"
    try:
        while not stop["flag"]:
            time.sleep(0.05)
            now = time.monotonic()
            stack.supervise(False)
            failed = [c for c in stack.children.values() if c.failed]
            if failed:
                reason = f"{failed[0].name} cannot start: {failed[0].last_line or 'its configuration was refused'}"
                break
            for line in goals.step(now, t0, monitor):
                say(f"{'up':<11}| {line}")
            if args.until_goal and goals.current is not None and goals.current.reached_at is not None:
                reason = "goal reached"
                break
            if now >= next_status:
                line = monitor.status_line(now - t0)
                if tty:
                    show_status(line)
                else:
                    say(f"{'status':<11}| {line}")
                next_status = now + (1.0 if tty else 5.0)
            if timeout and now - t0 > timeout:
                reason = f"timeout after {timeout:.0f} s"
                break
    finally:
        if tty:
            show_status("")
        planner_stats = _planner_cycles(node, stack)
        node.close()
        stack.stop()
    return _report(args, stack, monitor.seen, goals, t0, reason, planner_stats)


def _report(args: UpOptions, stack: Stack, s, goals: Goals, t0: float, reason: str,
            planner_stats: dict | None) -> int:
    """outcome.json (and --json), the truth's trail, and the one outcome line; the exit status."""
    first = goals.first
    reached = first is not None and first.reached_at is not None
    every = goals.outcome(t0)
    outcome = {
        "scenario": stack.scenario_name, "reached": reached, "reason": reason,
        "time_s": first.time_s if first else None,           # the first goal's (the scenario's)
        "goal_distance_m": first.distance_m if first else None,  # truth (sim) or odometry
        "startup_s": (first.sent_at - t0) if first and first.sent_at else None,
        "goals": every,                          # each goal of the run, the bus's too
        "collided": s.collided,
        "min_distance_m": s.min_gap_m if math.isfinite(s.min_gap_m) else None,
        "restarts": {n: c.restarts for n, c in stack.children.items() if c.restarts},
        "safety_limits": s.safety_limits,        # times the safety layer began to limit
        "path_length_m": s.path_m if s.truth is not None else None,
        "planner_cycles": planner_stats,         # after its warm-up: count, slow, p50/p99/max ms
    }
    _save_trail(stack.run_dir / "truth.npz", s)
    outcome["success"] = (all(g["reached"] for g in every) if every else True) and not s.collided
    (stack.run_dir / "outcome.json").write_text(json.dumps(outcome, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps(outcome, indent=2))
    md = outcome["min_distance_m"]
    say(f"{'outcome':<11}| {'goal reached' if reached else 'goal NOT reached'}"
        + (f" in {outcome['time_s']:.1f} s" if reached else f" ({reason})")
        + (f" | goals reached {sum(g['reached'] for g in every)}/{len(every)}" if len(every) > 1 else "")
        + f" | collisions {int(s.collided)}"
        + (f" | min distance to a person {md:.2f} m" if md is not None else "")
        + (f" | safety layer limited {s.safety_limits}×" if s.safety_limits else "")
        + (f" | restarts {outcome['restarts']}" if outcome["restarts"] else ""))
    return 0 if outcome["success"] else 1
