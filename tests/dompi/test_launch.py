"""What `dompi up` would start, without starting it: the sim wiring and the hardware wiring."""

from __future__ import annotations

import dataclasses
import math
import os

import pytest

from dompi.cli.main import build_parser
from dompi.errors import UserError
from dompi.launch.up import HARDWARE_GOAL_TIMEOUT_S, Stack, UpOptions


def args(**kw) -> UpOptions:
    """`dompi up`'s options as its own parser gives them (every default), then ``kw``."""
    ns = build_parser().parse_args(["up", "--port", "0", "--quiet", "--scenario", "crossing_walk",
                                    "--seed", "0"])
    return dataclasses.replace(UpOptions.from_args(ns), **kw)


def test_up_options_are_exactly_the_command_lines_options():
    """A field read but never parsed (the old `--tolerance`), or an option parsed and never
    read, fails here: the dataclass and the parser name the same things."""
    ns = build_parser().parse_args(["up"])
    parsed = set(vars(ns)) - {"func", "command", "sim"}      # --sim is the default, not a field
    assert parsed == {f.name for f in dataclasses.fields(UpOptions)}
    opts = UpOptions.from_args(build_parser().parse_args(["up", "--goal", "1", "2", "--tolerance", "0.5"]))
    assert opts.goal == (1.0, 2.0) and opts.tolerance == 0.5 and not opts.hardware


@pytest.mark.parametrize("argv, says", [
    (["up", "--goal", "1"], "--goal takes X Y or X Y THETA"),
    (["up", "--goal", "1", "2", "3", "4"], "--goal takes X Y or X Y THETA"),
    (["up", "--certs", "/tmp/x"], "--certs is for the secure profile"),
])
def test_up_options_refuse_what_cannot_run(argv, says):
    with pytest.raises(UserError, match=says):
        UpOptions.from_args(build_parser().parse_args(argv))


def test_sim_stack_points_the_services_at_the_simulated_devices(tmp_path):
    s = Stack(args(run_dir=str(tmp_path), rerun=str(tmp_path / "x.rrd")))
    assert list(s.children) == ["router", "sim", "lidar", "tracker", "planner", "base_bridge", "viz"]
    sim, lidar, bridge = s.children["sim"].env, s.children["lidar"].env, s.children["base_bridge"].env
    chassis_port = sim["DOMPI__SIM__SERVICE__CHASSIS"].rsplit(":", 1)[1]
    lidar_port = sim["DOMPI__SIM__SERVICE__LIDAR"].rsplit(":", 1)[1]
    assert bridge["CAN_INTERFACE"] == "slcan" and bridge["CAN_CHANNEL"].endswith(f":{chassis_port}")
    assert lidar["LIDAR_PORT"] == f"socket://127.0.0.1:{lidar_port}"
    assert bridge["DOMPI__BASE_BRIDGE__STATE_FILE"].startswith(str(tmp_path))
    assert all(c.env["DOMPI_ROUTER"] == s.endpoint for c in s.children.values())
    assert s.children["sim"].argv[-4:] == ["--scenario", "crossing_walk", "--seed", "0"]
    # the sim draws the episode and says which on --check-config: crossing_walk's goal in odom
    assert s.goal is None
    s.check_configs()
    x, y, theta, tol = s.goal
    assert math.hypot(x, y) > 5.0 and tol > 0.0
    assert s.scenario_name == "crossing_walk" and s.timeout_s > 0.0


def test_hardware_stack_runs_the_services_on_the_configured_devices(tmp_path):
    s = Stack(args(run_dir=str(tmp_path), hardware=True))
    assert list(s.children) == ["router", "lidar", "tracker", "planner", "base_bridge"]
    for c in s.children.values():                 # nothing points them anywhere but the config
        for key in ("CAN_INTERFACE", "CAN_CHANNEL", "LIDAR_PORT"):
            assert c.env.get(key) == os.environ.get(key)
        assert not any(k.startswith("DOMPI__SIM__") for k in c.env if k not in os.environ)
    assert s.goal is None


def test_a_goal_on_the_command_line_replaces_the_scenarios(tmp_path):
    s = Stack(args(run_dir=str(tmp_path), hardware=True, goal=[4.0, -1.0]))
    assert s.goal == (4.0, -1.0, None, 0.25)
    assert s.timeout_s == HARDWARE_GOAL_TIMEOUT_S == 120.0    # not 0 (a 60 s limit)
    s = Stack(args(run_dir=str(tmp_path), goal=[3.0, 0.0, 1.5], tolerance=0.4))
    s.check_configs()
    assert s.goal == (3.0, 0.0, 1.5, 0.4)                    # not the scenario's
    assert s.timeout_s > 0.0                                 # but the scenario's limit


class _Bus:
    """Stands in for the node: the monitor only registers handlers with it."""

    def watch_liveliness(self, service, on_change):
        pass

    def subscribe(self, topic, msg_type, handler, depth):
        pass


def test_the_status_line_shows_the_safety_layer_and_counts_its_interventions():
    from dompi.launch.monitor import Monitor
    from dompi.msgs import Safety

    m = Monitor(_Bus(), ["planner"], (0.6, 0.5))
    m.on_safety(Safety(action="clear", v_requested=0.8, v=0.8))
    assert "safety clear" in m.status_line(1.0)
    m.on_safety(Safety(action="approach", v_requested=0.8, v=0.41))
    assert "safety approach 0.41/0.80 m/s" in m.status_line(2.0)
    m.on_safety(Safety(action="stop", v_requested=0.8, v=0.0))     # still the same intervention
    m.on_safety(Safety(action="clear", v_requested=0.8, v=0.8))
    m.on_safety(Safety(action="no_scan", v_requested=0.5, v=0.0))
    assert m.seen.safety_limits == 2


def test_every_child_line_has_one_prefix_format(tmp_path, capsys):
    """`[sim] INFO x` shows as `sim        | INFO x`, a sub-logger's `[sim.devices] INFO y` as
    `sim        | INFO devices: y`; other lines as they are; the log file keeps them raw, each
    after the wall time it came (HH:MM:SS.mmm)."""
    import re
    import sys

    from dompi.launch.children import Child

    lines = ["[sim] INFO x", "[sim.devices] INFO y", "[simx] INFO z", "plain"]
    c = Child("sim", [sys.executable, "-c", "print(%r)" % "\n".join(lines)], dict(os.environ), tmp_path)
    c.start()
    c.proc.wait(30)
    c._reader.join(10)
    out = capsys.readouterr().out.splitlines()
    assert out == ["sim        | INFO x", "sim        | INFO devices: y", "sim        | [simx] INFO z",
                   "sim        | plain"]
    logged = (tmp_path / "sim.log").read_text().splitlines()
    stamp = re.compile(r"^\d\d:\d\d:\d\d\.\d{3} ")
    assert all(stamp.match(ln) for ln in logged), logged
    assert [ln[13:] for ln in logged] == lines
    assert c.last_line == "plain"


def test_the_status_line_is_cut_to_the_terminal_width(monkeypatch, capsys):
    import shutil

    from dompi.launch import children

    monkeypatch.setattr(shutil, "get_terminal_size", lambda fallback=(200, 24): os.terminal_size((40, 24)))
    children.show_status("x" * 100)
    drawn = capsys.readouterr().out.replace("\r\033[K", "").rstrip("\r")
    assert len(drawn) == 39 and drawn.endswith("…"), repr(drawn)
    children.show_status("")
