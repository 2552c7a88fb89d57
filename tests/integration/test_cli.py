"""The dompi command against live processes."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

from conftest import bus_env
from dompi.cli.main import build_parser
from test_bus import received


def test_echo_prints_decoded_messages(spawn):
    pub = spawn("pub")
    echo = spawn("echo", "odom", "--count", "2", cli=True)
    assert echo.popen.wait(20) == 0, echo.stderr()
    out = echo.stdout()
    assert out.count("# Odometry") == 2
    assert "x: 1.5" in out and "theta: 0.3" in out
    scan = spawn("echo", "scan", "--count", "1", cli=True)
    assert scan.popen.wait(20) == 0
    assert "ranges: <float32 800 min" in scan.stdout()
    assert "16 non-finite" in scan.stdout()
    pub.terminate_timed()


def test_hz_reports_the_rate(spawn, tmp_path):
    pub = spawn("pub", "0.05")
    out = tmp_path / "hz.json"
    hz = spawn("hz", "cmd_vel", "--duration", "3", "--json", str(out), cli=True)
    assert hz.popen.wait(20) == 0, hz.stderr()
    report = json.loads(out.read_text())["report"]
    assert 17.0 < report["rate_hz"] < 23.0, report
    assert "average rate:" in hz.stdout()
    assert report["stamp_age_mean_ms"] > 0
    pub.terminate_timed()


def test_goal_reaches_a_subscriber_and_says_that_no_planner_took_it(spawn):
    sub = spawn("sub")          # hears every topic, but is no planner: it never answers a goal
    assert sub.wait_for("alive")
    goal = spawn("goal", "4", "-2.5", "1.57", "--wait", "1", cli=True)
    assert goal.popen.wait(20) == 1, goal.stderr()
    assert "did not say it took the goal within 1 s" in goal.stderr()
    assert "goal sent" not in goal.stdout()
    goals = [r for r in received(sub) if r["topic"] == "goal"]
    assert len(goals) == 1
    sub.terminate_timed()


def test_goal_without_a_listener_says_so(spawn):
    goal = spawn("goal", "1", "2", "--wait", "0.5", cli=True)
    assert goal.popen.wait(20) == 1
    assert "nobody subscribes to dompi/" in goal.stderr()
    assert "Traceback" not in goal.stderr()


def test_stats_shows_a_nodes_counters(spawn):
    sub = spawn("sub")
    pub = spawn("pub")
    assert sub.wait_for('"topic"')
    stats = spawn("stats", "sub", cli=True)
    assert stats.popen.wait(20) == 0, stats.stderr()
    data = json.loads(stats.stdout())
    assert "connected" not in stats.stderr() and "closed" not in stats.stderr(), stats.stderr()
    assert data["node"] == "sub"
    assert data["subscriptions"]["odom"]["received"] > 0
    pub.terminate_timed()


def test_topics_and_nodes_list_what_runs_with_types_rates_and_publishers(spawn):
    sub = spawn("sub")
    pub = spawn("pub", "0.05")
    assert sub.wait_for('"topic"')
    topics = spawn("topics", "--duration", "2", cli=True)
    assert topics.popen.wait(30) == 0, topics.stderr()
    rows = {line.split()[0]: line.split() for line in topics.stdout().splitlines()[1:]}
    assert rows["odom"][1] == "Odometry" and rows["scan"][1] == "Scan"
    assert 12.0 < float(rows["odom"][2]) < 25.0, rows["odom"]          # published at 20 Hz
    assert rows["odom"][3] == "pub" and rows["odom"][4] == "sub"
    nodes = spawn("nodes", cli=True)
    assert nodes.popen.wait(30) == 0, nodes.stderr()
    listed = {line.split()[0]: line for line in nodes.stdout().splitlines()[1:]}
    assert set(listed) == {"pub", "sub"}, nodes.stdout()
    assert "odom" in listed["pub"] and "scan" in listed["sub"]
    pub.terminate_timed()
    sub.terminate_timed()


def test_echo_says_when_a_topic_is_silent_and_shows_stamps_as_time_and_age(spawn):
    quiet = spawn("echo", "/odom", "--wait", "1", "--count", "1", cli=True)
    assert quiet.wait_for("nothing on dompi/", 20, stream="stderr"), quiet.stderr()
    assert f"dompi/{spawn.robot}/odom in 1 s (still listening" in quiet.stderr()
    pub = spawn("pub")
    assert quiet.popen.wait(20) == 0, quiet.stderr()
    stamp = [ln for ln in quiet.stdout().splitlines() if ln.startswith("stamp:")]
    assert stamp and re.match(r"stamp: \d+\.\d{3} \(20\d\d-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z, "
                              r"-?\d+\.\d\d s ago\)$", stamp[0]), stamp
    pub.terminate_timed()


def test_bench_bus_writes_the_promised_json(router, tmp_path):
    out = tmp_path / "bus.json"
    proc = subprocess.run(
        [sys.executable, "-m", "dompi", "bench", "bus", "--count", "200", "--warmup", "20",
         "--json", str(out)],
        env=bus_env(router, "bench"), capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    for kind in ("scan", "cmd_vel"):
        r = data[kind]
        assert r["count"] > 150, r
        assert 0 < r["p50_ms"] <= r["p99_ms"] <= r["max_ms"] < 1000
        assert r["transport"]["p50_ms"] <= r["p50_ms"]
    assert data["setup"]["scan_payload_bytes"] > 6400
    assert "| scan | handler |" in proc.stdout


def test_every_subcommand_has_help(capsys):
    parser = build_parser()
    for argv in (["router"], ["echo"], ["hz"], ["goal"], ["stats"], ["demo"], ["nodes"], ["topics"],
                 ["bench", "bus"]):
        with pytest.raises(SystemExit) as done:
            parser.parse_args([*argv, "--help"])
        assert done.value.code == 0
        assert "usage: dompi" in capsys.readouterr().out


def test_help_lists_every_scenario_and_planner_name(capsys):
    from pathlib import Path

    from sim.bench.registry import PLANNERS, VARIANTS

    scenarios = sorted(p.stem for p in (Path(__file__).parents[2] / "sim" / "scenarios").glob("*.yaml"))
    assert len(scenarios) >= 6
    parser = build_parser()
    for argv, want in ((["up"], scenarios), (["bench", "scenarios"], scenarios + [*PLANNERS, *VARIANTS]),
                       (["bench", "encounters"], [*PLANNERS, *VARIANTS])):
        with pytest.raises(SystemExit):
            parser.parse_args([*argv, "--help"])
        text = " ".join(capsys.readouterr().out.split())      # argparse wraps lines
        missing = [n for n in want if n not in text]
        assert not missing, (argv, missing)


def test_the_cli_parses_without_importing_the_planner():
    """Every container's healthcheck is `dompi health`: a probe that imported the planner's
    critics (numba) cost about 0.9 s of CPU and timed out inside a busy container."""
    code = ("import sys; from dompi.cli.main import build_parser; build_parser().parse_args(['health', 'sim']); "
            "print(' '.join(m for m in ('numba', 'services.planner.params', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "", f"imported for a parse: {out.stdout}"


def test_a_bad_number_is_an_argument_error(capsys):
    with pytest.raises(SystemExit) as done:
        build_parser().parse_args(["goal", "one", "2"])
    assert done.value.code == 2
    assert "'one' is not a number" in capsys.readouterr().err


@pytest.mark.parametrize("argv,word", [
    (["goal", "nan", "0"], "'nan' is not a finite number"),
    (["goal", "inf", "0"], "'inf' is not a finite number"),
    (["goal", "1e7", "0"], "1e7 is outside [-1e+06, 1e+06] m"),
    (["goal", "1", "0", "--tolerance", "-1"], "argument --tolerance: -1 is outside (0, 100] m"),
    (["goal", "1", "0", "--wait", "nan"], "argument --wait: 'nan' is not a finite number"),
    (["up", "--sim", "--goal", "nan", "0"], "argument --goal: 'nan' is not a finite number"),
    (["up", "--sim", "--goal", "1"], "argument --goal: expected X Y [THETA], got 1 numbers"),
    (["up", "--port", "99999"], "argument --port: 99999 is not a TCP port"),
    (["echo", "bad topic!"], "argument TOPIC: topic 'bad topic!' must be"),
    (["hz", "odom//x"], "argument TOPIC: topic 'odom//x' must be"),
])
def test_a_bad_argument_is_one_line_and_exit_2_before_anything_starts(argv, word):
    """Refused by the parser: nothing is started, no traceback, the argument named."""
    proc = subprocess.run([sys.executable, "-m", "dompi", *argv], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert word in proc.stderr and "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith(("dompi", "usage"))
    assert proc.stdout == ""


def test_a_leading_slash_on_a_topic_is_the_ros_habit_and_is_accepted():
    args = build_parser().parse_args(["echo", "/odom"])
    assert args.topic == "odom"
    assert build_parser().parse_args(["hz", "/base/state"]).topic == "base/state"


def test_dompi_up_checks_every_configuration_before_it_starts_anything(tmp_path):
    """Each service checks its configuration (--check-config) before anything starts: a bad one
    is one line naming the service and the key, exit 2, and no process was started."""
    env = dict(bus_env("tcp/127.0.0.1:1", "cfgerr"), DOMPI__PLANNER__OPTIMIZER__TEMPERATURE="abc")
    env.pop("DOMPI_ROUTER")
    run = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "dompi", "up", "--sim", "--port", "0", "--quiet",
                           "--run-dir", str(run)], capture_output=True, text=True, timeout=150, env=env)
    assert proc.returncode == 2, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "planner: DOMPI__PLANNER__OPTIMIZER__TEMPERATURE / params.yaml: " \
           "planner.optimizer.temperature must be a number (got 'abc')" in proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    assert not (run / "logs").exists() and not (run / "outcome.json").exists(), "nothing started"


def test_device_addresses_that_can_never_work_are_refused_not_retried(tmp_path):
    """An unknown CAN interface or serial URL scheme is a configuration error (exit 2), named,
    not a device to retry for ever; without --run-dir no empty run directory is left."""
    env = dict(bus_env("tcp/127.0.0.1:1", "devs"), CAN_INTERFACE="bogus", LIDAR_PORT="foo://x",
               TMPDIR=str(tmp_path))
    env.pop("DOMPI_ROUTER")
    proc = subprocess.run([sys.executable, "-m", "dompi", "up", "--hardware", "--port", "0", "--quiet"],
                          capture_output=True, text=True, timeout=150, env=env)
    assert proc.returncode == 2, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "lidar: LIDAR_PORT: 'foo://x' has an unknown serial URL scheme 'foo'" in proc.stderr
    assert "base_bridge: CAN_INTERFACE: unknown CAN interface 'bogus'" in proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    assert not list(tmp_path.glob("dompi-up-*")), "a failed start leaves no run directory"
    for module, var in (("services.lidar", "LIDAR_PORT"), ("services.base_bridge", "CAN_INTERFACE")):
        one = subprocess.run([sys.executable, "-m", module, "--check-config"], capture_output=True,
                             text=True, timeout=120, env=env)
        assert one.returncode == 2 and var in one.stderr.strip().splitlines()[-1], one.stderr


@pytest.mark.parametrize("argv", [["goal", "1", "0", "--wait", "1"], ["stats", "planner", "--timeout", "1"]])
def test_tools_give_up_in_their_wait_when_no_router_answers(argv):
    from dompi.router import free_port

    nobody = f"tcp/127.0.0.1:{free_port()}"       # nothing listens there
    proc = subprocess.run([sys.executable, "-m", "dompi", *argv, "--router", nobody],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert lines[-1] == f"dompi {argv[0]}: no zenoh router answers at {nobody} (waited 1 s)"
    assert "Traceback" not in proc.stderr
