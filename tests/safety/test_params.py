"""The safety layer's parameters against what they describe: the firmware's quick-stop ramp, the
simulated chassis that stands in for it, and the robot's footprint elsewhere in the config."""

from __future__ import annotations

import re

import pytest

from dompi.config import REPO_ROOT, load
from dompi.planning import Footprint
from dompi.safety import SafetyLayer, SafetyParams
from sim.config import load_config


def firmware_param(name: str) -> float:
    text = (REPO_ROOT / "firmware" / "core" / "params.c").read_text()
    m = re.search(rf"p->{name}\s*=\s*([0-9.]+)f?;", text)
    assert m, f"{name} not found in firmware/core/params.c"
    return float(m.group(1))


def test_the_fields_brake_no_harder_than_the_firmware_quick_stop_ramp():
    p = load().section("safety", SafetyParams)
    radius, track = firmware_param("wheel_radius_m"), firmware_param("track_width_m")
    ramp = firmware_param("quick_stop_rad_s2") * radius            # m/s² at the rim
    assert p.brake_decel_mps2 <= ramp
    assert p.brake_yaw_decel_rps2 <= 2 * ramp / track              # both sides ramp, opposite ways
    # and the lockstep chassis brakes as the firmware does when asked for a quick stop
    robot = load_config().robot
    assert robot.quick_stop_decel_mps2 == pytest.approx(ramp, rel=0.02)
    assert robot.quick_stop_yaw_decel_rps2 <= 2 * ramp / track


def test_one_footprint_for_the_layer_the_planner_and_the_viewer_and_the_sim_body_matches_it():
    cfg = load()
    fp = cfg.footprint                                   # robot.footprint, the one definition
    assert Footprint() == Footprint.of(fp)               # the code's default is the same body
    robot = load_config().robot                          # the body the simulator simulates
    assert (fp.length_m, fp.width_m) == (robot.length_m, robot.width_m)
    moved = load(env={"DOMPI__ROBOT__FOOTPRINT__LENGTH_M": "0.8"})
    assert moved.footprint.length_m == 0.8 and moved.robot == cfg.robot
    assert SafetyLayer(cfg.section("safety", SafetyParams), Footprint.of(moved.footprint)).hl == 0.4


@pytest.mark.parametrize("key,value,word", [
    ("BRAKE_DECEL_MPS2", ".inf", "brake_decel_mps2"),
    ("MARGIN_M", "-0.1", "margin_m"),
    ("TIMEOUT_ACTION", "coast", "timeout_action"),
    ("SCAN_TIMEOUT_S", ".nan", "scan_timeout_s"),
])
def test_a_bad_safety_parameter_is_refused_naming_the_key(key, value, word):
    from dompi.config import ConfigError

    with pytest.raises(ConfigError, match=word):
        load(env={f"DOMPI__SAFETY__{key}": value}).section("safety", SafetyParams)
