"""The ``dompi`` command: one entry point for the router, the bus tools and the benchmarks.

Each subcommand imports its module only when chosen, so ``dompi --help`` stays fast and a bench
that needs numba does not slow down ``dompi echo``.
"""

from __future__ import annotations

import argparse
import importlib
import math
import sys

from .. import keys
from ..errors import UserError

EPILOG = """\
environment:
  DOMPI_ROUTER   zenoh endpoint of the router (default tcp/127.0.0.1:7447)
  DOMPI_ROBOT    robot id, the <robot> in dompi/<robot>/<topic> (default r1)
  DOMPI_CERTS    a `dompi certs` directory: mutual TLS to a tls/ router (the secure profile)
  DOMPI_CONFIG   parameter file (default config/params.yaml)
  DOMPI_LOG      log level (DEBUG, INFO, WARNING)

examples:
  dompi router                     # start the local zenoh router
  dompi certs --dir certs --robot r1   # a site CA and a certificate per service
  dompi nodes                      # what runs: nodes, what they publish and subscribe to
  dompi topics                     # every topic: type, rate, publishers, subscribers
  dompi echo odom                  # print odometry as it arrives
  dompi hz scan                    # lidar rate, jitter and stamp age
  dompi goal 10 0                  # drive to x=10 m, y=0 m, any heading
  dompi bench bus --json out.json  # one-hop latency through the router
  dompi bench scenarios --scenario crossing_walk --planner pure_pursuit --runs 10
"""


def _call(module: str, func: str = "run", absolute: bool = False):
    """Defer the import of a subcommand's module until it runs."""

    def runner(args):
        mod = importlib.import_module(module) if absolute else importlib.import_module(module, __package__)
        return getattr(mod, func)(args)

    return runner


def _bus_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", help="robot id (default: DOMPI_ROBOT, then params.yaml, then r1)")
    p.add_argument("--router", help="zenoh endpoint (default: DOMPI_ROUTER, then params.yaml)")


def _number(text: str) -> float:
    """A finite number: NaN and infinity are never a valid argument."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def _within(lo: float, hi: float, unit: str, lo_open: bool = False):
    """A finite number in [lo, hi] (or (lo, hi]), for arguments that become message fields."""

    def parse(text: str) -> float:
        value = _number(text)
        if value < lo or value > hi or (lo_open and value == lo):
            raise argparse.ArgumentTypeError(
                f"{text} is outside {'(' if lo_open else '['}{lo:g}, {hi:g}] {unit}")
        return value

    return parse


def _port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port number") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"{value} is not a TCP port (0-65535; 0: any free one)")
    return value


def _topic(text: str) -> str:
    """A topic as dompi names it (``scan``, ``base/state``); a leading '/' (the ROS habit) is fine."""
    topic = text.strip().lstrip("/")
    try:
        keys.key(topic, keys.DEFAULT_ROBOT)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return topic


_SECONDS = _within(0.0, 3600.0, "s", lo_open=True)


def _graph_options(p: argparse.ArgumentParser) -> None:
    """`dompi topics` and `dompi nodes`: how long to wait for answers, and the bus."""
    p.add_argument("--wait", type=_SECONDS, default=2.0,
                   help="seconds for the router and the nodes to answer (default 2)")
    _bus_options(p)


_COORD = _within(-1e6, 1e6, "m")          # the bounds every pose field of a message has
_HEADING = _within(-1e3, 1e3, "rad")


def _int_at_least(lo: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < lo:
            raise argparse.ArgumentTypeError(f"must be at least {lo} (got {value})")
        return value
    return parse


_positive_int = _int_at_least(1)
_nonneg_int = _int_at_least(0)


def _scenario_names() -> list[str]:
    from pathlib import Path
    return sorted(p.stem for p in (Path(__file__).parents[2] / "sim" / "scenarios").glob("*.yaml"))


def _planner_names() -> list[str]:
    """Every planner a bench can run: the registry's, and the DO-MPPI variants."""
    from sim.bench.registry import PLANNERS, VARIANTS

    return [*PLANNERS, *VARIANTS]


def _encounter_families() -> list[str]:
    """The family names, read from the file alone: no simulator import for `dompi --help`."""
    from pathlib import Path

    import yaml

    spec = Path(__file__).resolve().parents[2] / "sim" / "encounters" / "families.yaml"
    return list(yaml.safe_load(spec.read_text())["families"])


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="dompi",
        description="dompi: a Zenoh-based robot runtime with a DO-MPPI local planner.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    _bus_tools(sub)
    _up(sub)
    _benches(sub)
    return parser


def _bus_tools(sub) -> None:
    """The router and the tools on the bus: echo, topics, nodes, hz, goal, stats, demo, health."""
    for add in (_tool_router, _tool_certs, _tool_echo, _tool_topics, _tool_nodes, _tool_hz,
                _tool_goal, _tool_stats, _tool_demo, _tool_health):
        add(sub)


def _tool_router(sub) -> None:
    """`dompi router`."""
    p = sub.add_parser("router", help="run the embedded zenoh router",
                       description="Run a zenoh router (zenoh-python in router mode) configured "
                                   "from config/zenoh-router.json5. Stop it with Ctrl-C.")
    p.add_argument("-c", "--config", help="router config file (default: zenoh.router_config); -c as zenohd takes it")
    p.add_argument("--listen", action="append", metavar="ENDPOINT",
                   help="endpoint to listen on instead of the file's, e.g. tcp/127.0.0.1:7448 "
                        "(repeatable)")
    p.add_argument("--certs", metavar="DIR", help="the secure profile: mutual TLS with the "
                   "certificates of `dompi certs` in DIR, and access control (deny by default)")
    p.add_argument("--robot", action="append", metavar="ID",
                   help="a robot this router serves (repeatable; default the configured robot)")
    p.add_argument("--identity", metavar="NAME", help="the router's certificate (default router.<first robot>)")
    p.add_argument("--peer", action="append", metavar="NAME",
                   help="a router meshed with this one, by certificate name: router.operator or "
                        "router.<robot> (repeatable)")
    p.add_argument("--connect", action="append", metavar="ENDPOINT",
                   help="another router to mesh with, e.g. tls/10.0.0.1:7447 (repeatable)")
    p.add_argument("--print-config", action="store_true", help="print the configuration and exit")
    p.add_argument("--write-config", metavar="FILE", help="write the configuration to FILE (for "
                   "zenohd -c or dompi router --config) and exit")
    p.add_argument("--certs-at", metavar="DIR", help="with --write-config: where the router will "
                   "find --certs (a container's mount, e.g. /etc/dompi/certs)")
    p.set_defaults(func=_call("..router", "cli"))


def _tool_certs(sub) -> None:
    """`dompi certs`."""
    p = sub.add_parser("certs", help="make the site CA and a certificate per service and robot",
                       description="Write a site CA (once) and one certificate per subject: "
                                   "<service>.<robot> for every robot, and viz, operator, "
                                   "router.operator. Existing certificates are kept unless --renew.")
    p.add_argument("--dir", required=True, help="where the certificates go (never commit it)")
    p.add_argument("--robot", action="append", required=True, metavar="ID", help="a robot (repeatable)")
    p.add_argument("--host", action="append", default=[], metavar="NAME|IP",
                   help="a name or address a router is dialled at, for its certificate "
                        "(repeatable; localhost and 127.0.0.1 always)")
    p.add_argument("--days", type=_within(1, 3650, "days"), default=365, help="validity (default 365)")
    p.add_argument("--renew", action="store_true", help="issue every leaf certificate again")
    p.set_defaults(func=_call("..certs", "cli"))


def _tool_echo(sub) -> None:
    """`dompi echo`."""
    p = sub.add_parser("echo", help="print the messages on a topic",
                       description="Decode and print each message on dompi/<robot>/TOPIC. Arrays "
                                   "are summarised unless --arrays is given. Bad payloads are "
                                   "reported and skipped.")
    p.add_argument("topic", metavar="TOPIC", type=_topic,
                   help="e.g. scan, odom, tracks, cmd_vel, base/state, safety")
    p.add_argument("--count", type=_nonneg_int, default=0, help="exit after this many messages")
    p.add_argument("--arrays", action="store_true", help="print arrays in full")
    p.add_argument("--wait", type=_within(0.0, 3600.0, "s", lo_open=True), default=5.0,
                   help="seconds for the router to answer, and after which a silent topic is "
                        "said to be silent (it keeps listening; default 5)")
    _bus_options(p)
    p.set_defaults(func=_call("..tools.echo"))


def _tool_topics(sub) -> None:
    """`dompi topics`."""
    p = sub.add_parser("topics", help="list the topics on the bus: type, rate, publishers",
                       description="Listen on dompi/<robot>/** for --duration and list every topic "
                                   "seen or declared by a node: its message type, its rate, the "
                                   "nodes that publish and subscribe to it (ros2 topic list -v).")
    p.add_argument("--duration", type=_SECONDS, default=2.0, help="seconds to listen (default 2)")
    _graph_options(p)
    p.set_defaults(func=_call("..tools.graph", "topics"))


def _tool_nodes(sub) -> None:
    """`dompi nodes`."""
    p = sub.add_parser("nodes", help="list the nodes alive on the bus and their topics",
                       description="List the nodes whose liveliness token is alive on "
                                   "dompi/<robot>/health/*, with the topics each publishes and "
                                   "subscribes to (from its stats; ros2 node list).")
    _graph_options(p)
    p.set_defaults(func=_call("..tools.graph", "nodes"))


def _tool_hz(sub) -> None:
    """`dompi hz`."""
    p = sub.add_parser("hz", help="measure the rate of a topic",
                       description="Print, once a second, the rate of TOPIC, the min/max/std of "
                                   "the period and the age of each message's stamp on arrival.")
    p.add_argument("topic", metavar="TOPIC", type=_topic)
    p.add_argument("--window", type=int, default=100, help="messages in the sliding window")
    p.add_argument("--duration", type=float, default=0.0, help="exit after this many seconds")
    p.add_argument("--json", help="write the last report to this file on exit")
    _bus_options(p)
    p.set_defaults(func=_call("..tools.hz"))


def _tool_goal(sub) -> None:
    """`dompi goal`."""
    p = sub.add_parser("goal", help="send a navigation goal",
                       description="Publish a Goal at (X, Y) metres in the odom frame, with an "
                                   "optional final heading THETA in radians. Waits for a "
                                   "subscriber and for the planner to say it took the goal; "
                                   "exits 1 if nobody listens, the planner refuses the goal or "
                                   "does not answer.")
    p.add_argument("x", type=_COORD, metavar="X")
    p.add_argument("y", type=_COORD, metavar="Y")
    p.add_argument("theta", type=_HEADING, nargs="?", default=None, metavar="THETA")
    p.add_argument("--tolerance", type=_within(0.0, 100.0, "m", lo_open=True), default=0.25,
                   help="position tolerance, m")
    p.add_argument("--frame", default="odom", help="frame of X, Y (default odom)")
    p.add_argument("--wait", type=_within(0.0, 3600.0, "s"), default=3.0,
                   help="seconds to wait for a subscriber, and then for its answer")
    _bus_options(p)
    p.set_defaults(func=_call("..tools.goal"))


def _tool_stats(sub) -> None:
    """`dompi stats`."""
    p = sub.add_parser("stats", help="show a running service's counters",
                       description="Ask SERVICE (a node name, e.g. planner) for its counters: "
                                   "messages received, dropped as malformed or on overflow, "
                                   "handler errors, timer overruns.")
    p.add_argument("service", metavar="SERVICE")
    p.add_argument("--timeout", type=_number, default=2.0)
    _bus_options(p)
    p.set_defaults(func=_call("..tools.stats"))


def _tool_demo(sub) -> None:
    """`dompi demo`."""
    p = sub.add_parser("demo", help="the bus and the planner on their own, recorded "
                                    "(make demo runs `dompi up --sim`)",
                       description="A zenoh router and two processes exchanging messages (latency "
                                   "measured), then DO-MPPI through crossing_walk in the lockstep "
                                   "simulator, both in one Rerun recording. The whole distributed "
                                   "stack is `dompi up --sim`, which is what `make demo` runs.")
    p.add_argument("--rerun", metavar="FILE.rrd", help="write a Rerun recording here")
    p.add_argument("--count", type=int, default=500, help="messages of each kind")
    p.set_defaults(func=_call("sim.bench.demo", absolute=True))


def _tool_health(sub) -> None:
    """`dompi health`."""
    p = sub.add_parser("health", help="exit 0 while a service's liveliness token is alive",
                       description="Check once whether SERVICE is alive on the bus (its liveliness "
                                   "token): exit 0 alive, 1 not alive, 2 router unreachable.")
    p.add_argument("service")
    p.add_argument("--timeout", type=float, default=1.0, help="seconds to wait for the answer")
    p.add_argument("--quiet", action="store_true")
    _bus_options(p)
    p.set_defaults(func=_call("..tools.health"))


def _up(sub) -> None:
    """`dompi up`: the whole stack."""
    p = sub.add_parser("up", help="the whole stack, every service its own process",
                       description="Start the router and every service as separate processes "
                                   "(with --sim, the real-time simulator standing in for the "
                                   "devices), supervise them, send the scenario's goal and report "
                                   "the outcome. Exit 0 only when the goal is reached without a "
                                   "collision.")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--sim", action="store_true", help="the simulator stands in for the devices (default)")
    where.add_argument("--hardware", action="store_true", help="the robot's real devices from config")
    p.add_argument("--scenario", help="sim scenario: a YAML file or one of " + ", ".join(_scenario_names())
                   + " (default sim.service.scenario)")
    p.add_argument("--seed", type=_nonneg_int, help="batch seed of the scenario's episode (default sim.service.seed)")
    p.add_argument("--run", type=_nonneg_int, help="run of the episode under that seed, as the "
                                                  "lockstep bench numbers them (default sim.service.run)")
    out = p.add_mutually_exclusive_group()
    out.add_argument("--rerun", metavar="FILE.rrd", help="record the run to a Rerun file")
    out.add_argument("--rerun-spawn", action="store_true", help="show the run in a Rerun viewer")
    p.add_argument("--goal", nargs="+", type=_COORD, metavar="X Y [THETA]",
                   help="the goal in odom (metres, rad) instead of the scenario's; with --hardware, the only goal")
    p.add_argument("--tolerance", type=_within(0.0, 100.0, "m", lo_open=True), default=0.25,
                   help="position tolerance of --goal, m (default 0.25)")
    p.add_argument("--until-goal", action="store_true", help="stop when the goal is reached")
    p.add_argument("--timeout", type=float, metavar="SEC", help="give up after this long")
    p.add_argument("--port", type=_port, help="router port (0: any free one; default zenoh.router's)")
    p.add_argument("--secure", action="store_true", help="the secure profile: every link mutual "
                   "TLS, the router's access control on (certificates from --certs, else a "
                   "fresh site CA in the run directory)")
    p.add_argument("--certs", metavar="DIR", help="with --secure: a `dompi certs` directory")
    p.add_argument("--robot", help="robot id (default: config)")
    p.add_argument("--run-dir", help="where logs, up.json and outcome.json go (default: a new temp dir)")
    p.add_argument("--json", metavar="FILE", help="write the outcome here too")
    p.add_argument("--quiet", action="store_true", help="do not echo the services' logs")
    p.set_defaults(func=_call("..launch.up"))


def _benches(sub) -> None:
    """`dompi bench ...`: every benchmark."""
    bench = sub.add_parser("bench", help="benchmarks (print a table, write JSON)",
                           description="Benchmarks. Each prints a table and can write JSON.")
    bsub = bench.add_subparsers(dest="bench", metavar="BENCH", required=True)
    for add in (_bench_bus, _bench_scenarios, _bench_encounters, _bench_live, _bench_replay, _bench_table,
                _bench_planner, _bench_tracker, _bench_pipeline, _bench_safety, _bench_lidar,
                _bench_sim):
        add(bsub)


def _bench_bus(bsub) -> None:
    """`dompi bench bus`."""
    p = bsub.add_parser("bus", help="one-hop latency between two processes via the router",
                        description="Start a zenoh router and a receiver process, send scan-sized "
                                    "(800 float32 ranges) and CmdVel messages, and report the "
                                    "one-hop latency percentiles.")
    p.add_argument("--json", metavar="FILE", help="write the results here")
    p.add_argument("--count", type=int, default=2000, help="timed messages of each kind")
    p.add_argument("--warmup", type=int, default=200, help="untimed messages sent first")
    p.add_argument("--rate", type=_number, default=500.0, help="send rate, Hz")
    p.add_argument("--router", help="use this running router instead of starting one")
    p.add_argument("--secure", action="store_true",
                   help="run it over plain TCP and over mutual TLS with access control, side by side")
    p.set_defaults(func=_call("..bench.bus"))


def _bench_scenarios(bsub) -> None:
    """`dompi bench scenarios`."""
    p = bsub.add_parser("scenarios", help="planners × scenarios in the lockstep simulator",
                        description="Run N seeded episodes of each scenario with each planner in "
                                    "the lockstep simulator (scan → tracks → planner → robot at "
                                    "0.05 s) on spawned workers; print a markdown table per "
                                    "scenario, write every episode as JSON and plot the paper's "
                                    "Fig. 3 and one trajectory per planner.")
    p.add_argument("--scenario", nargs="+", required=True, metavar="NAME_OR_FILE",
                   help="scenario names in sim/scenarios/ (" + ", ".join(_scenario_names())
                        + ") or paths to YAML files")
    p.add_argument("--planner", nargs="+", required=True, metavar="NAME",
                   help="planners: " + ", ".join(_planner_names()))
    p.add_argument("--runs", type=int, default=50, help="episodes per scenario and planner")
    p.add_argument("--seed", type=int, default=0, help="batch seed; same seed, same numbers")
    p.add_argument("--workers", type=int, default=0, help="worker processes (default: 2)")
    p.add_argument("--tracks", default="truth", choices=["truth", "tracker", "none"],
                   help="what the planners get as tracks: ground truth of the pedestrians the "
                        "scan sees, the tracker's output on the simulated scan, or nothing")
    p.add_argument("--safety", default="on", choices=["on", "off"],
                   help="the safety layer (config safety) between each planner and the robot, as "
                        "the base bridge runs it (default on; off for the paper's setting)")
    p.add_argument("--json", metavar="FILE", help="write the aggregate and every episode here")
    p.add_argument("--plot", metavar="FILE.png",
                   help="write the Fig. 3-style figure here, and FILE_trajectories.png")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_call("sim.bench.batch", absolute=True))


def _bench_encounters(bsub) -> None:
    """`dompi bench encounters`."""
    p = bsub.add_parser("encounters", help="the encounter suite: every family, tracker in the loop",
                        description="Families of everyday encounters with people (sim/encounters/"
                                    "families.yaml), drawn per seed on a held-out split, run in "
                                    "the lockstep simulator with the tracker on the simulated "
                                    "scan, the service's planner and the safety layer; writes "
                                    "OUT.md, OUT.json and the worst run of each family as "
                                    "OUT_<family>.png. Tune on --split dev; report --split eval.")
    p.add_argument("--family", nargs="+", metavar="NAME", choices=_encounter_families(),
                   help="a subset of: " + ", ".join(_encounter_families()))
    p.add_argument("--runs", type=_positive_int, default=0, help="runs per family (default 50)")
    p.add_argument("--quick", action="store_true", help="8 runs per family: a few minutes")
    p.add_argument("--split", default="eval", choices=["dev", "eval", "eval2"],
                   help="dev: batch seed 0, to look at and tune on; eval (default): seed 10^6, "
                        "held out, for every number reported; eval2: seed 2·10^6, a second "
                        "held-out draw, only ever measured, never traced")
    p.add_argument("--people", default="blind", choices=["blind", "reactive"],
                   help="blind: they walk their course whatever the robot does (the worst case); "
                        "reactive: the social force model, they steer round the robot")
    p.add_argument("--tracks", default="tracker", choices=["tracker", "truth", "none"],
                   help="the tracker on the simulated scan (default: the real system), ground "
                        "truth of the people the scan sees, or nothing")
    p.add_argument("--planner", metavar="NAME",
                   help="one of " + ", ".join(_planner_names()) + "; default: the service's "
                        "(planner.service.variant in config/params.yaml)")
    p.add_argument("--safety", default="on", choices=["on", "off"],
                   help="the safety layer between planner and robot (default on, as on the robot)")
    p.add_argument("--map", default="on", choices=["on", "off"],
                   help="on (default): the planner and the tracker have the building's map and "
                        "the planner its route, as a robot with a map has; off: no map, only the "
                        "goal, as the live bench (dompi bench live) runs")
    p.add_argument("--ranges", metavar="FILE", default="",
                   help="a dev probe: a YAML file shaped like families.yaml whose keys replace its "
                        "ranges (e.g. sim/encounters/probes/narrow_corridor_head_on.yaml); only "
                        "with --split dev")
    p.add_argument("--workers", type=int, default=0, help="worker processes (default: 2)")
    p.add_argument("--foresight", action="store_true",
                   help="judge every contact with blind people: could a robot at the planner's "
                        "limits that knew their whole future have avoided it (sim/bench/foresight.py)")
    p.add_argument("--out", default="results/encounters", help="output path without extension")
    p.add_argument("--no-plot", action="store_true", help="no figures")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_call("sim.bench.encounters", absolute=True))


def _bench_live(bsub) -> None:
    """`dompi bench live`."""
    p = bsub.add_parser("live", help="whole dompi up episodes beside the lockstep bench",
                        description="Run each scenario's episodes as users run the robot: a "
                                    "whole `dompi up --sim` per episode (router, sim, lidar, "
                                    "tracker, planner and base bridge as processes, wall clock, "
                                    "no map, the service's planner), scored from the sim's ground "
                                    "truth; then the same episodes (same batch seed and runs) in "
                                    "the lockstep simulator. Writes OUT.md, OUT.json and "
                                    "OUT_run0.png. Scenarios: " + ", ".join(_scenario_names()) + "; or an "
                                    "encounter family as encounter:NAME (encounter:head_on, "
                                    "encounter:crossing+reactive).")
    p.add_argument("--scenario", nargs="+", metavar="NAME_OR_FILE",
                   help="default: static same_direction_slow crossing_fast crossing_walk")
    p.add_argument("--runs", type=_positive_int, default=10, help="episodes per scenario (default 10)")
    p.add_argument("--first-run", type=_nonneg_int, default=0,
                   help="the first run's number (default 0): --first-run 5 --runs 5 is runs 5-9")
    p.add_argument("--split", default="eval", choices=["dev", "eval", "eval2"],
                   help="dev: batch seed 0, to look at; eval (default): seed 10^6, to report; "
                        "eval2: seed 2·10^6, a second held-out draw, only ever measured")
    p.add_argument("--lockstep", default="tracker", choices=["tracker", "truth", "off"],
                   help="the lockstep bench beside it, with the tracker (default) or ground-truth tracks")
    p.add_argument("--episode-timeout", type=_within(0.0, 3600.0, "s"), default=0.0,
                   help="kill an episode's stack after this long (default: its limit + 90 s)")
    p.add_argument("--workers", type=int, default=0, help="lockstep worker processes (default: 2)")
    p.add_argument("--run-dir", help="where each episode's run directory goes (default: a temp dir)")
    p.add_argument("--out", default="results/bench_live", help="output path without extension")
    p.add_argument("--no-plot", action="store_true", help="no figure")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_call("sim.bench.live", absolute=True))


def _bench_replay(bsub) -> None:
    """`dompi bench replay`."""
    p = bsub.add_parser("replay", help="a live run replayed to a time, then the planner drives (lockstep)",
                        description="Replay a live episode's run directory (dompi bench live "
                                    "--run-dir, or a temp dir it names) in the lockstep simulator: "
                                    "the same drawing, the robot made to follow the live trail "
                                    "(truth.npz) until each time T while the tracker, planner and "
                                    "safety layer see it all and decide unheeded; from T on the "
                                    "planner drives. One row per T: which state of the live robot "
                                    "decides the outcome, as a repeatable episode to trace.")
    p.add_argument("run_dir", metavar="RUN_DIR", help="a live episode's run directory")
    p.add_argument("--until", nargs="+", type=_within(0.0, 3600.0, "s"), required=True, metavar="T",
                   help="replay the live trail to these times (s of sim time), one episode each")
    p.add_argument("--scenario", help="default: from RUN_DIR's name (<scenario>-<seed>-<run>)")
    p.add_argument("--seed", type=int, help="batch seed (default: from RUN_DIR's name)")
    p.add_argument("--run", type=int, help="run (default: from RUN_DIR's name)")
    p.add_argument("--planner", help="default: the service's (planner.service.variant)")
    p.add_argument("--tracks", default="tracker", choices=["tracker", "live", "truth", "none"],
                   help="the tracker on the lockstep's scans (default); live: the tracks the live "
                        "stack had, as they arrived (RUN_DIR/tracks.npz); or ground truth")
    p.add_argument("--map", default="off", choices=["on", "off"],
                   help="off (default): no map, as live; on: the building's map, as the lockstep bench")
    p.add_argument("--out", help="write OUT.md and OUT.json (path without extension)")
    p.set_defaults(func=_call("sim.bench.replay", absolute=True))


def _bench_table(bsub) -> None:
    """`dompi bench table`."""
    p = bsub.add_parser("table", help="the paper's comparison: 4 planners × its scenarios",
                        description="DO-MPPI, MPPI, DWA and MPC over static, same_direction_slow, "
                                    "crossing_fast and crossing_walk, 50 runs each (--quick: 10); "
                                    "writes OUT.md (beside the paper's numbers), OUT.json, OUT.png.")
    p.add_argument("--quick", action="store_true", help="10 runs instead of 50")
    p.add_argument("--runs", type=int, default=0, help="override the number of runs")
    p.add_argument("--scenario", nargs="+", metavar="NAME_OR_FILE", help="a subset of scenarios")
    p.add_argument("--planner", nargs="+", metavar="NAME",
                   help="a subset of planners: " + ", ".join(_planner_names()))
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=0)
    p.add_argument("--tracks", default="truth", choices=["truth", "tracker", "none"])
    p.add_argument("--safety", default="off", choices=["on", "off"],
                   help="the safety layer between planner and robot (default off: the paper's setting)")
    p.add_argument("--out", default="results/table", help="output path without extension")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=_call("sim.bench.table", absolute=True))


def _bench_planner(bsub) -> None:
    """`dompi bench planner`."""
    p = bsub.add_parser("planner", help="DO-MPPI cycle time and its breakdown",
                        description="Time the DO-MPPI optimizer cycle (noise, rollout, every "
                                    "critic, update, smoothing) on a fixed scene and print p50/p90/"
                                    "p99 and the time of each stage and critic.")
    p.add_argument("--samples", type=int, default=2000, help="K")
    p.add_argument("--steps", type=int, default=30, help="T")
    p.add_argument("--obstacles", type=int, default=10, help="tracked people")
    p.add_argument("--cycles", type=int, default=300)
    p.add_argument("--variant", metavar="NAME",
                   help="time the whole cycle as this variant runs it (its K, T, lane, pace), "
                        "e.g. do_mppi_yield; --samples and --steps are then the variant's")
    p.add_argument("--json", metavar="FILE", help="write the results here")
    p.set_defaults(func=_call("sim.bench.planner_cycle", absolute=True))


def _bench_tracker(bsub) -> None:
    """`dompi bench tracker`."""
    p = bsub.add_parser("tracker", help="the tracker against simulated ground truth",
                        description="Run the tracker on the simulator's scans of each scenario "
                                    "and report position RMSE, velocity RMSE 0.5 s and 1.0 s after "
                                    "first sight, ID switches, false confirmed tracks per minute, "
                                    "time to confirm and ms per scan.")
    p.add_argument("--scenario", nargs="+", metavar="NAME_OR_FILE",
                   help="scenario names (" + ", ".join(_scenario_names()) + "), YAML files or "
                        "encounter families (encounter:group)")
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--first-run", type=int, default=0, help="the first run's number (default 0)")
    p.add_argument("--follow", metavar="RUN_DIR",
                   help="a live run directory (dompi bench live --run-dir): the robot on its live "
                        "trail in place of pure pursuit; the drawing from the directory's name, "
                        "or from --scenario, --seed/--split and --first-run")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--split", choices=("dev", "eval", "eval2"),
                   help="an encounter split's batch seed, in place of --seed")
    p.add_argument("--scans", choices=("instant", "live"), default="instant",
                   help="instant: each revolution at one instant, as the lockstep bench takes it; "
                        "live: swept on the drifting sample grid, binned and de-skewed, as the live "
                        "tracker gets it")
    p.add_argument("--map", choices=("on", "off"), default="on",
                   help="give the tracker the building's map (default on; live has none)")
    p.add_argument("--json", metavar="FILE", help="write the results here")
    p.set_defaults(func=_call("sim.bench.tracker", absolute=True))


def _bench_pipeline(bsub) -> None:
    """`dompi bench pipeline`."""
    p = bsub.add_parser("pipeline", help="scan→tracks→cmd_vel latency on the live simulated stack",
                        description="Start the whole simulated stack (router, sim, lidar, tracker, "
                                    "planner, base_bridge as processes), drive a scenario, and "
                                    "measure scan→tracks and scan→cmd_vel latency, p50/p99.")
    p.add_argument("--scenario", default="crossing_walk")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--duration", type=float, default=30.0, help="seconds of driving at most")
    p.add_argument("--json", metavar="FILE",
                   help="write the results here (make bench writes results/bench_pipeline.json)")
    p.set_defaults(func=_call("..bench.pipeline"))


def _bench_safety(bsub) -> None:
    """`dompi bench safety`."""
    p = bsub.add_parser("safety", help="the safety layer's check per command on 800-beam scans",
                        description="Time SafetyLayer.limit (what the base bridge runs on every "
                                    "command) on random rooms, posts, people and requests; and "
                                    "taking a scan in, and building the safety topic's field.")
    p.add_argument("--scenes", type=int, default=300, help="random scans")
    p.add_argument("--commands", type=int, default=20, help="requests checked per scan")
    p.add_argument("--beams", type=int, default=800)
    p.add_argument("--people", type=int, default=4, help="tracked people per scene, at most")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", metavar="FILE",
                   help="write the results here (make bench writes results/bench_safety.json)")
    p.set_defaults(func=_call("..bench.safety"))


def _bench_lidar(bsub) -> None:
    """`dompi bench lidar`."""
    p = bsub.add_parser("lidar", help="RPLIDAR revolution decoding and scan building, per revolution")
    p.add_argument("--json", metavar="FILE",
                   help="write the results here (make bench writes results/bench_lidar.json)")
    p.set_defaults(func=_call("sim.bench.lidar_decode", absolute=True))


def _bench_sim(bsub) -> None:
    """`dompi bench sim`."""
    p = bsub.add_parser("sim", help="speed of the simulator and of the harness",
                        description="Time one world step with 5 pedestrians and an 800-beam scan, "
                                    "and the harness's share of an episode with a planner that "
                                    "takes 2.5 ms a step.")
    p.add_argument("--json", metavar="FILE", help="write the results here")
    p.set_defaults(func=_call("sim.bench.speed", absolute=True))


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "up" and args.goal is not None and len(args.goal) not in (2, 3):
        parser.error(f"argument --goal: expected X Y [THETA], got {len(args.goal)} numbers")
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        print(f"dompi: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
