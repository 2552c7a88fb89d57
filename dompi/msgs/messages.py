"""Every message that crosses a Zenoh key in dompi, one dataclass each.

Units are SI (m, rad, s, m/s, rad/s, V). Frames: ``odom`` is the world-fixed odometry frame the
planner and tracker work in; ``base_link`` is the robot body (x forward, y left); ``laser`` is the
lidar's own frame. Ranges and limits below are sanity bounds that catch corrupt or unit-confused
data, not the robot's operating limits (those live in config/params.yaml).
"""

from __future__ import annotations

import math
import numpy as np

from .codec import (
    Message,
    Record,
    array,
    boolean,
    f64,
    i64,
    opt_f64,
    message,
    record,
    records,
    text,
)

# Header fields shared by every message. Stamps are wall-clock seconds (time.time()).
_STAMP = dict(lo=0.0, hi=1e10)
_SEQ = dict(lo=0, hi=2**64 - 1)
_POS = dict(lo=-1e6, hi=1e6)  # metres: far beyond any building, catches mm/m mix-ups
_SPEED = dict(lo=-100.0, hi=100.0)  # m/s or rad/s
_ANGLE = dict(lo=-1e3, hi=1e3)  # radians; unnormalised yaw is allowed, garbage is not


@message
class Scan(Message):
    """One 360° lidar revolution.

    ``ranges[i]`` is measured at ``angle_min + i * angle_increment`` (radians, counter-clockwise in
    ``frame_id``); a beam with no valid return is ``+inf`` (REP-117 style), NaN is never sent.
    ``intensities`` is empty or one value per beam (RPLIDAR quality, 0–63 in standard scan mode).
    ``stamp`` is when the last beam was measured. A spinning head measures the beams one after the
    other: from ``first_beam`` on, each next beam is ``time_increment`` seconds later, at the next
    index for a positive increment and the previous one (wrapping) for a negative one, as
    ROS's LaserScan counts them; 0 says the whole scan was taken at ``stamp``.
    """

    TOPIC = "scan"
    stamp: float = f64(**_STAMP)
    seq: int = i64(**_SEQ)
    frame_id: str = text("laser")
    angle_min: float = f64(-math.pi, -2 * math.pi, 2 * math.pi)
    angle_increment: float = f64(2 * math.pi / 800, -1.0, 1.0)
    scan_time: float = f64(0.1, 0.0, 10.0)
    time_increment: float = f64(0.0, -1.0, 1.0)   # s from one beam to the next measured (0: all at stamp)
    first_beam: int = i64(0, 0, 1 << 20)          # the beam measured first in the revolution
    range_min: float = f64(0.15, 0.0, 1e3)
    range_max: float = f64(12.0, 0.0, 1e3)
    ranges: np.ndarray = array("<f4", (None,), lo=0.0, hi=1e3, allow_inf=True)
    intensities: np.ndarray = array("<f4", (None,), lo=0.0, hi=1e6)

    def _consistency(self):
        if len(self.intensities) not in (0, len(self.ranges)):
            return "intensities must be empty or one per range"
        if self.first_beam >= max(len(self.ranges), 1):
            return "first_beam must index a beam"
        if self.range_min > self.range_max:
            return "range_min must not exceed range_max"
        return None


@record
class Track(Record):
    """One tracked obstacle in the ``odom`` frame.

    ``covariance`` is the 4×4 covariance of the state [x, y, vx, vy]; ``radius_var`` that of the
    radius. ``age`` is seconds since first seen, ``hits`` the number of scans that matched it.
    ``structure``: its detections stood where the scans never saw through (a wall piece, a box
    corner, a pillar, or someone who has stood there since before they were seen): it is reported
    standing, and a planner may treat it as the structure it most likely is.
    """

    id: int = i64(0, 0, 2**63 - 1)
    x: float = f64(0.0, **_POS)
    y: float = f64(0.0, **_POS)
    vx: float = f64(0.0, **_SPEED)
    vy: float = f64(0.0, **_SPEED)
    radius: float = f64(0.3, 0.0, 100.0)
    radius_var: float = f64(0.0, 0.0, 1e4)
    covariance: np.ndarray = array("<f8", (4, 4), lo=-1e6, hi=1e6)
    age: float = f64(0.0, 0.0, 1e9)
    hits: int = i64(0, 0, 2**32 - 1)
    confirmed: bool = boolean(False)
    structure: bool = boolean(False)


@message
class Tracks(Message):
    """Every live track after one scan; the scan's stamp, so latency is measurable end to end."""

    TOPIC = "tracks"
    stamp: float = f64(**_STAMP)
    seq: int = i64(**_SEQ)
    frame_id: str = text("odom")
    tracks: list = records(Track, max_len=1000)


@message
class Odometry(Message):
    """Robot pose in ``odom`` and body-frame velocity, from wheel odometry fused with the IMU."""

    TOPIC = "odom"
    stamp: float = f64(**_STAMP)
    seq: int = i64(**_SEQ)
    frame_id: str = text("odom")
    x: float = f64(0.0, **_POS)
    y: float = f64(0.0, **_POS)
    theta: float = f64(0.0, **_ANGLE)
    v: float = f64(0.0, **_SPEED)
    w: float = f64(0.0, **_SPEED)


CONTROL_MODES = ("standby", "can", "remote", "unknown")
CAN_LINK_STATES = ("ok", "silent", "error_passive", "bus_off", "down")


@message
class BaseState(Message):
    """Chassis health as the base bridge sees it: mode, e-stop, faults, battery, CAN link."""

    TOPIC = "base/state"
    stamp: float = f64(**_STAMP)
    seq: int = i64(**_SEQ)
    control_mode: str = text("unknown", choices=CONTROL_MODES)
    estop: bool = boolean(False)
    fault_bits: int = i64(0, 0, 2**32 - 1)
    battery_v: float = f64(0.0, 0.0, 100.0)
    can_link: str = text("down", choices=CAN_LINK_STATES)
    rx_errors: int = i64(0, 0, 2**63 - 1)
    tx_errors: int = i64(0, 0, 2**63 - 1)


@message
class Goal(Message):
    """Where to go, in ``frame_id``; ``theta`` None means any final heading is fine."""

    TOPIC = "goal"
    stamp: float = f64(**_STAMP)
    seq: int = i64(**_SEQ)
    frame_id: str = text("odom")
    x: float = f64(0.0, **_POS)
    y: float = f64(0.0, **_POS)
    theta: float | None = opt_f64(**_ANGLE)
    tolerance: float = f64(0.25, 0.0, 100.0)
    yaw_tolerance: float = f64(0.25, 0.0, 2 * math.pi)


@message
class Path(Message):
    """The global reference path: N poses [x, y, theta] in ``frame_id``, start to goal."""

    TOPIC = "plan"
    stamp: float = f64(**_STAMP)
    seq: int = i64(**_SEQ)
    frame_id: str = text("odom")
    poses: np.ndarray = array("<f8", (None, 3), **_POS)


@message
class LocalPlan(Message):
    """What the local planner chose and why, for viewing and debugging.

    ``trajectory`` is the chosen T×3 rollout [x, y, theta]; ``samples`` S×T×3 a few sampled
    rollouts with their ``sample_costs``; ``predictions`` M×T×2 the obstacle centres the dynamic
    critic assumed over the horizon; ``status`` is "ok" or the reason the command is zero.
    ``goal_stamp`` is the stamp of the last goal the planner received, taken or refused (0 before
    any): a sender knows its goal was heard, and whether taken, from the first status that names it.
    """

    TOPIC = "local_plan"
    stamp: float = f64(**_STAMP)
    seq: int = i64(**_SEQ)
    frame_id: str = text("odom")
    trajectory: np.ndarray = array("<f4", (None, 3), **_POS)
    samples: np.ndarray = array("<f4", (None, None, 3), **_POS)
    sample_costs: np.ndarray = array("<f4", (None,), allow_inf=True)  # the control cost can be < 0
    predictions: np.ndarray = array("<f4", (None, None, 2), **_POS)
    status: str = text("ok")
    cycle_ms: float = f64(0.0, 0.0, 1e6)
    goal_stamp: float = f64(**_STAMP)

    def _consistency(self):
        if len(self.sample_costs) != len(self.samples):
            return "sample_costs must hold one cost per sample"
        return None


@message
class CmdVel(Message):
    """Body-frame velocity command: forward speed ``v`` (m/s) and yaw rate ``w`` (rad/s).

    ``source_stamp`` is the stamp of the newest perception input the command was planned from
    (the tracks', i.e. their scan's; 0 when none), so scan-to-command latency is measurable."""

    TOPIC = "cmd_vel"
    stamp: float = f64(**_STAMP)
    seq: int = i64(**_SEQ)
    v: float = f64(0.0, **_SPEED)
    w: float = f64(0.0, **_SPEED)
    source_stamp: float = f64(0.0, 0.0, 1e10)


@message
class SimTruth(Message):
    """Ground truth from the simulator, for tests and metrics only; services never read it.

    ``pedestrians`` is P×5 [x, y, vx, vy, radius] in ``odom``, ``pedestrian_ids`` their ids.
    """

    TOPIC = "sim/truth"
    stamp: float = f64(**_STAMP)
    seq: int = i64(**_SEQ)
    sim_time: float = f64(0.0, 0.0, 1e9)
    x: float = f64(0.0, **_POS)
    y: float = f64(0.0, **_POS)
    theta: float = f64(0.0, **_ANGLE)
    v: float = f64(0.0, **_SPEED)
    w: float = f64(0.0, **_SPEED)
    pedestrians: np.ndarray = array("<f8", (None, 5), lo=-1e6, hi=1e6)
    pedestrian_ids: np.ndarray = array("<i8", (None,), lo=0)
    collision: bool = boolean(False)

    def _consistency(self):
        if len(self.pedestrian_ids) != len(self.pedestrians):
            return "pedestrian_ids must hold one id per pedestrian"
        return None


SAFETY_ACTIONS = ("clear", "slowdown", "approach", "stop", "no_scan", "off")
SAFETY_LIMITING = ("approach", "stop", "no_scan")   # the actions that hold the robot below its request


@message
class Safety(Message):
    """What the safety layer in the base bridge did to the latest command, and why.

    ``action`` is one of SAFETY_ACTIONS (dompi/safety/layer.py says what each means); the
    requested and the sent (v, ω); ``field`` the protective field of the request as a closed
    polyline and ``triggers`` the returns inside it (both robot frame, M×2); ``scan_age`` the age of
    the scan the check used (-1: none)."""

    TOPIC = "safety"
    stamp: float = f64(**_STAMP)
    seq: int = i64(**_SEQ)
    action: str = text("clear", choices=SAFETY_ACTIONS)
    reason: str = text("")
    v_requested: float = f64(0.0, **_SPEED)
    w_requested: float = f64(0.0, **_SPEED)
    v: float = f64(0.0, **_SPEED)
    w: float = f64(0.0, **_SPEED)
    scan_age: float = f64(-1.0, -1.0, 1e9)
    field: np.ndarray = array("<f4", (None, 2), lo=-1e3, hi=1e3)
    triggers: np.ndarray = array("<f4", (None, 2), lo=-1e3, hi=1e3)


ALL_MESSAGES = (Scan, Tracks, Odometry, BaseState, Goal, Path, LocalPlan, CmdVel, SimTruth, Safety)
