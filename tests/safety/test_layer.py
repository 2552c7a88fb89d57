"""The safety layer: its guarantee as a property, and each action on constructed scenes."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dompi.msgs import Scan, Track
from dompi.planning import Footprint
from dompi.safety import SafetyLayer, SafetyParams
from dompi.safety import field as fld

from safety_scenes import INC, N, scan_of_points, wall_scan


def layer(**changes) -> SafetyLayer:
    tracks = changes.pop("tracks", None)
    p = dataclasses.replace(SafetyParams(), **changes)
    if tracks is not None:
        p = dataclasses.replace(p, tracks=dataclasses.replace(p.tracks, **tracks))
    return SafetyLayer(p)


def brake_and_check(xs, ys, v, w, p: SafetyParams, dt=0.002):
    """Run the returned command for the latency, then brake along its curvature at the
    configured decelerations; the smallest distance from any point to the body, over the motion."""
    lat = p.command_period_s + p.actuator_delay_s
    if abs(v) < 1e-12 and abs(w) < 1e-12:
        return math.inf
    beta = math.inf
    if v:
        beta = p.brake_decel_mps2 / abs(v)
    if w:
        beta = min(beta, p.brake_yaw_decel_rps2 / abs(w))
    t_stop = lat + 1.0 / beta
    ts = np.arange(0.0, t_stop + dt, dt)
    prog = np.where(ts <= lat, ts, lat + (ts - lat) - 0.5 * beta * (ts - lat) ** 2)
    prog = np.minimum(prog, lat + 0.5 / beta)
    hl, hw = Footprint().half_length, Footprint().half_width
    worst = math.inf
    for q in prog:
        bx, by, th = fld._pose_at(v, w, q)
        c, s = math.cos(th), math.sin(th)
        dx, dy = xs - bx, ys - by
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        qx, qy = np.abs(lx) - hl, np.abs(ly) - hw
        d = np.hypot(np.maximum(qx, 0), np.maximum(qy, 0)) + np.minimum(np.maximum(qx, qy), 0)
        worst = min(worst, float(d.min()))
    return worst


points = st.lists(st.tuples(st.floats(-4, 4), st.floats(-4, 4)), min_size=1, max_size=40)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(pts=points, v=st.floats(-0.5, 1.0), w=st.floats(-1.5, 1.5),
       straight=st.booleans(), spin=st.booleans())
def test_braking_from_the_returned_command_never_reaches_a_return(pts, v, w, straight, spin):
    """For random returns, speeds and curvatures (straight lines and turns in place included),
    the robot that runs on for the latency and then brakes at the configured decelerations from
    the returned command never comes within the margin of a return that was outside it."""
    if straight:
        w = 0.0
    if spin:
        v = 0.0
    p = SafetyParams()
    lay = SafetyLayer(p)
    xs, ys = np.array([q[0] for q in pts]), np.array([q[1] for q in pts])
    hl, hw, m = lay.hl, lay.hw, p.margin_m
    # the field is only promised for returns outside the margin, and beyond the lidar's minimum range
    keep = ~((np.abs(xs) <= hl + m + 1e-3) & (np.abs(ys) <= hw + m + 1e-3)) & (np.hypot(xs, ys) > 0.16)
    if not keep.any():
        return
    scan = scan_of_points(xs[keep], ys[keep], fill=11.5)   # a far room all round
    assert lay.on_scan(scan, (0.0, 0.0, 0.0))
    sx, sy = lay.points((0.0, 0.0, 0.0))
    d = lay.limit(v, w, now=100.05, pose=(0.0, 0.0, 0.0))
    assert abs(d.v) <= abs(v) + 1e-12 and abs(d.w) <= abs(w) + 1e-12
    if d.reason.endswith("straight only"):   # the arc refused, its speed alone allowed
        assert d.w == 0.0 and d.v * v > 0.0
    elif d.reason.endswith("turn only"):     # the arc and its speed alone refused, its turn not
        assert d.v == 0.0 and d.w * w > 0.0
    elif abs(v) > 1e-9 and abs(d.v) > 1e-9:   # the curvature is kept
        assert d.w / d.v == pytest.approx(w / v, rel=1e-9, abs=1e-9)
    assert brake_and_check(sx, sy, d.v, d.w, p) >= m - 1e-6


def test_straight_at_a_wall_the_speed_is_the_largest_that_stops_with_the_margin():
    p = SafetyParams()
    lay = SafetyLayer(p)
    p = dataclasses.replace(p, warning=dataclasses.replace(p.warning, enabled=False))
    lay = SafetyLayer(p)
    lay.on_scan(wall_scan(0.6), (0, 0, 0))
    d = lay.limit(1.0, 0.0, now=100.05, pose=(0, 0, 0), velocity=(0.7, 0.0))
    free = 0.6 - lay.hl - p.margin_m
    lat, a = p.command_period_s + p.actuator_delay_s, p.brake_decel_mps2
    expected = a * (-lat + math.sqrt(lat * lat + 2 * free / a))
    assert d.action == "approach" and not d.quick_stop   # the robot (0.7 m/s) is below the limit
    assert d.v == pytest.approx(expected, rel=0.02)
    assert d.v * lat + d.v ** 2 / (2 * a) == pytest.approx(free, rel=0.04)
    # at 0.85 m/s the robot itself cannot stop in time any more: stop, at the quick-stop ramp
    d = lay.limit(1.0, 0.0, now=100.05, pose=(0, 0, 0), velocity=(0.85, 0.0))
    assert (d.action, d.v, d.quick_stop) == ("stop", 0.0, True)
    # farther away the wall is only in the warning field: a speed cap, no quick stop
    lay = SafetyLayer(SafetyParams())
    lay.on_scan(wall_scan(1.2, stamp=100.1), (0, 0, 0))
    d = lay.limit(1.0, 0.0, now=100.15, pose=(0, 0, 0))
    assert d.action == "slowdown" and d.v == pytest.approx(p.warning.speed_mps) and not d.quick_stop
    lay.on_scan(wall_scan(5.0, stamp=100.2), (0, 0, 0))
    assert lay.limit(1.0, 0.0, now=100.25, pose=(0, 0, 0)).action == "clear"


def test_pure_rotation_stays_allowed_when_it_sweeps_nothing():
    lay = layer()
    lay.on_scan(wall_scan(0.6), (0, 0, 0))   # 0.3 m in front of the bumper
    assert lay.limit(1.0, 0.0, now=100.05, pose=(0, 0, 0)).action == "approach"
    # the corners sweep a circle of radius 0.39 m, 0.49 m with the margin; the wall is farther
    d = lay.limit(0.0, 1.0, now=100.05, pose=(0, 0, 0))
    assert (d.action, d.w) == ("clear", 1.0)
    # a post 12 cm off the bumper, right of centre: turning left swings the front-right corner
    # into it within 0.2 rad (limited, not refused); turning right it is 1 rad away (clear)
    post = layer()
    post.on_scan(scan_of_points([0.42], [-0.2], fill=6.0), (0, 0, 0))
    d = post.limit(0.0, 1.5, now=100.05, pose=(0, 0, 0))
    assert d.action == "approach" and 0.0 < d.w < 1.5
    assert post.limit(0.0, -1.5, now=100.05, pose=(0, 0, 0)).action == "clear"


def test_a_return_inside_the_margin_blocks_going_at_it_not_going_away():
    lay = layer()
    lay.on_scan(wall_scan(0.35), (0, 0, 0))   # 5 cm off the front bumper
    assert lay.limit(0.5, 0.0, now=100.05, pose=(0, 0, 0)).action == "stop"
    d = lay.limit(-0.3, 0.0, now=100.05, pose=(0, 0, 0))
    assert d.v == pytest.approx(-0.3) and d.action == "clear"


def test_facing_a_wall_a_refused_arc_still_lets_its_speed_through_straight():
    # 8 cm off the bumper (dev split, `head_on` in a corridor: the robot stopped facing the wall,
    # asked to back off turning, was refused for good, and timed out): backing off turning
    # swings a corner at the wall, backing off straight does not: that is sent
    lay = layer()
    lay.on_scan(wall_scan(0.38), (0, 0, 0))
    d = lay.limit(-0.1, 0.9, now=100.05, pose=(0, 0, 0))
    assert (d.action, d.v, d.w) == ("approach", -0.1, 0.0) and d.reason.endswith("straight only")
    d = lay.limit(0.3, 0.9, now=100.05, pose=(0, 0, 0))
    assert (d.action, d.v, d.w) == ("stop", 0.0, 0.0), "forward is at the wall, turning or not"


def test_stopped_at_an_angle_by_a_wall_straightening_up_is_let_through():
    # the dev split's `head_on` run 26, a 2 m corridor: the robot stepped aside and stopped at
    # 40° to the wall, its margin's corner at the wall; the person walking down the corridor
    # would clip its back corner. It asks to drive on straightening up: that swings its front
    # corner through the square corner of its margin, but never nearer the wall than the margin
    # (0.12 m): the arc is sent whole. Driving on straight is at the wall; turning in while
    # driving is too, and its turn alone, on the spot, keeps the corners off the wall
    heading = math.radians(40.0)
    wall_x = np.arange(-2.0, 3.0, 0.01)
    wx, wy = wall_x, np.full_like(wall_x, 0.52)     # the wall, 0.52 m to the left of the centre
    c, s = math.cos(heading), math.sin(heading)
    xs, ys = c * wx + s * wy, -s * wx + c * wy                      # in the robot's frame
    lay = layer()
    assert lay.on_scan(scan_of_points(xs, ys, fill=6.0), (0, 0, 0))
    d = lay.limit(0.3, -0.9, now=100.05, pose=(0, 0, 0))
    assert (d.action, d.v, d.w) == ("clear", 0.3, -0.9), d
    assert lay.limit(0.3, 0.0, now=100.05, pose=(0, 0, 0)).action == "stop"
    d = lay.limit(0.3, 0.9, now=100.05, pose=(0, 0, 0))
    assert (d.action, d.v, d.w) == ("approach", 0.0, 0.9) and d.reason.endswith("turn only"), d
    # the kernels: a point in the square margin's corner, beyond the body's corner, is taken
    # deeper only by a motion towards that corner (not by one in across the nearest side that
    # leaves it farther from the body); turning on the spot, a point beyond the corners'
    # circle and the margin is never reached; driving on at it, it is at once
    hl, hw, m = lay.hl, lay.hw, lay.p.margin_m
    assert not fld._deepening(0.39, 0.33, -0.30, 0.36, hl, hw)
    assert fld._deepening(0.39, 0.33, -0.30, -0.36, hl, hw)
    box = (-hl - m, hl + m, hw + m, hl, hw)
    on_the_spot, straight = fld._turn_reach(0.0, 0.9, hl + m, hl, hw), fld._turn_reach(0.3, 0.0, hl + m, hl, hw)
    assert fld._point_time(0.39, 0.33, 0.0, 0.9, *box, on_the_spot) == math.inf
    assert fld._point_time(0.39, 0.33, 0.3, 0.0, *box, straight) == 0.0


def test_a_robot_still_turning_at_an_angle_by_a_wall_is_not_stopped_by_the_margins_square_corner():
    # the dev split's head_on run 112: in a 1.84 m corridor the robot stood turned 44° to the
    # wall, its front corner 0.14 m from it, and asked to straighten up. Each cycle its turn
    # alone was let through on the spot; the next, still turning at 0.22 rad/s with 1 cm/s of
    # creep, its present motion was "cannot stop": the wall lay inside the square corner of the
    # margin that the corner sweeps, though no point of the body comes within the margin of
    # it. It stood at the angle, its back corner in the walker's way, until walked into
    a = math.radians(44.0)
    t = np.arange(-2.0, 2.0, 0.01)
    xs, ys = 0.409 + t * math.cos(a), -0.3376 + t * math.sin(a)
    lay = layer()
    assert lay.on_scan(scan_of_points(xs, ys, fill=6.0), (0, 0, 0))
    d = lay.limit(0.3, 1.0, now=100.05, pose=(0, 0, 0), velocity=(0.01, 0.22))
    assert (d.action, d.v, d.w) == ("clear", 0.3, 1.0), d
    assert lay.limit(0.3, 0.0, now=100.05, pose=(0, 0, 0)).v < 0.05, "driving at the wall is not"
    # the kernel: turning about a centre 5 cm to the side, a point beyond the far corners'
    # circle about it and the margin is never reached, however it crosses the square corner;
    # one inside that circle is at once, where the motion takes it deeper
    hl, hw, m = lay.hl, lay.hw, lay.p.margin_m
    box = (-hl - m, hl + m, hw + m, hl, hw)
    assert math.hypot(0.409, -0.3376 - 0.05) >= math.hypot(hl, hw + 0.05) + m
    reach = fld._turn_reach(0.011, 0.22, hl + m, hl, hw)
    assert reach == math.hypot(hl, hw + 0.05) + m
    assert fld._point_time(0.409, -0.3376, 0.011, 0.22, *box, reach) == math.inf
    assert fld._point_time(-0.2, -0.3, 0.011, 0.22, *box, reach) == 0.0


def test_an_arc_let_through_only_at_a_crawl_is_refused_for_its_speed_alone():
    # the dev split's `overtaking` run 26, at the corner of an L-shaped corridor: a wall behind
    # and right of the robot, which asks to turn left, driving on; the turn swings its back
    # corner into the wall, so the arc is let through at 3 cm/s: standing, for 5 s on end.
    # Straight on, the back corner leaves the wall: that is sent
    xs = np.arange(-1.2, 0.3, 0.01)
    ys = -0.098 - 0.261 * (xs + 1.168)     # (5 cm nearer than there: within the margin)
    lay = layer()
    assert lay.on_scan(scan_of_points(xs, ys, fill=6.0), (0, 0, 0))
    d = lay.limit(0.46, 0.74, now=100.05, pose=(0, 0, 0), velocity=(0.02, 0.04))
    assert (d.action, d.v, d.w) == ("approach", 0.46, 0.0) and d.reason.endswith("straight only")
    # a turn the other way swings the back corner off the wall: its arc is kept
    d = lay.limit(0.46, -0.3, now=100.05, pose=(0, 0, 0), velocity=(0.02, 0.04))
    assert d.w != 0.0 and d.w / d.v == pytest.approx(-0.3 / 0.46)


def test_the_present_motion_counts_when_the_request_is_slower_than_the_robot():
    """At 1 m/s, 0.3 m before a wall, a request for 0.1 m/s is still a stop: the robot is not
    at 0.1 m/s yet."""
    lay = layer()
    lay.on_scan(wall_scan(0.6), (0, 0, 0))
    d = lay.limit(0.1, 0.0, now=100.05, pose=(0, 0, 0), velocity=(1.0, 0.0))
    assert d.action == "stop" and d.v == 0.0 and d.quick_stop
    assert lay.limit(0.1, 0.0, now=100.05, pose=(0, 0, 0), velocity=(0.1, 0.0)).v > 0.0


def test_ego_motion_since_the_scan_is_taken_out():
    """The scan was taken 0.8 m further back than the robot is now: the wall is closer."""
    lay = layer()
    lay.on_scan(wall_scan(2.0), (-0.8, 0.0, 0.0))
    at_scan = layer()
    at_scan.on_scan(wall_scan(1.2), (0.0, 0.0, 0.0))
    d = lay.limit(1.0, 0.0, now=100.05, pose=(0.0, 0.0, 0.0))
    e = at_scan.limit(1.0, 0.0, now=100.05, pose=(0.0, 0.0, 0.0))
    assert d.free_time_s == pytest.approx(e.free_time_s, abs=0.02)
    assert d.free_time_s < 1.0


def test_no_scan_within_the_timeout_stops_or_creeps():
    lay = layer()
    d = lay.limit(0.5, 0.2, now=100.0)
    assert (d.action, d.v, d.w) == ("no_scan", 0.0, 0.0) and d.quick_stop
    lay.on_scan(wall_scan(5.0), (0, 0, 0))
    assert lay.limit(0.5, 0.0, now=100.29).action == "clear"
    assert lay.limit(0.5, 0.0, now=100.31).action == "no_scan"
    creep = layer(timeout_action="creep", creep_speed_mps=0.1)
    d = creep.limit(0.5, 0.2, now=100.0)
    assert d.action == "no_scan" and d.v == pytest.approx(0.1) and d.w == pytest.approx(0.04)


@pytest.mark.parametrize("ranges,why", [
    (np.zeros(N), "valid"),                 # all below the minimum range
    (np.full(N, np.inf), "valid"),          # nothing returned: a blinded lidar, not an empty room
    (np.full(17, 2.0), "revolution"),       # the wrong beam count for its increment
])
def test_absurd_scans_are_counted_and_never_clear_the_field(ranges, why):
    lay = layer()
    scan = Scan(stamp=100.0, ranges=ranges.astype(np.float32), angle_min=-math.pi, angle_increment=INC)
    assert not lay.on_scan(scan, (0, 0, 0))
    assert lay.counters.bad_scans == 1 and why in lay.counters.last_bad
    assert lay.limit(0.5, 0.0, now=100.05).action == "no_scan"


def test_out_of_order_and_duplicate_scans_are_dropped_and_counted():
    lay = layer()
    assert lay.on_scan(wall_scan(0.9, stamp=101.0), (0, 0, 0))
    assert not lay.on_scan(wall_scan(5.0, stamp=100.9), (0, 0, 0))
    assert not lay.on_scan(wall_scan(5.0, stamp=101.0), (0, 0, 0))
    assert lay.counters.old_scans == 2
    assert lay.limit(1.0, 0.0, now=101.05, pose=(0, 0, 0)).action == "slowdown"


def person(x, y, vx, vy, confirmed=True):
    return Track(id=1, x=x, y=y, vx=vx, vy=vy, radius=0.25, covariance=np.zeros((4, 4)),
                 hits=5, confirmed=confirmed)


def test_a_tracked_person_walking_into_the_path_limits_before_the_scan_does():
    """A person 1.2 m ahead walking towards the robot at 1.4 m/s: the raw scan alone (static
    returns) would let the robot go on; their predicted course does not."""
    room = wall_scan(6.0)
    lay = layer()
    lay.on_scan(room, (0, 0, 0))
    lay.on_tracks([person(1.2, 0.0, -1.4, 0.0)], stamp=100.0)
    d = lay.limit(0.8, 0.0, now=100.05, pose=(0, 0, 0))
    assert d.action in ("approach", "stop") and d.v < 0.8 and "person" in d.reason
    # walking away, or a tentative track where only confirmed ones count, or tracks switched
    # off: no limit
    for tracks, params in (([person(1.2, 0.0, 1.4, 0.0)], {}),
                           ([person(1.2, 0.0, -1.4, 0.0, confirmed=False)], {"confirmed_only": True}),
                           ([person(1.2, 0.0, -1.4, 0.0)], {"enabled": False})):
        other = layer(tracks=params)
        other.on_scan(room, (0, 0, 0))
        other.on_tracks(tracks, stamp=100.0)
        assert other.limit(0.8, 0.0, now=100.05, pose=(0, 0, 0)).action == "clear"


def test_switched_off_it_passes_everything():
    lay = layer(enabled=False)
    d = lay.limit(1.0, 0.5, now=0.0)
    assert (d.v, d.w, d.action, d.quick_stop) == (1.0, 0.5, "off", False)


def test_the_field_outline_grows_with_speed_and_bends_with_the_turn():
    lay = layer()
    slow, fast = lay.field_outline(0.2, 0.0), lay.field_outline(1.0, 0.0)
    assert fast[:, 0].max() > slow[:, 0].max() > 0.4
    left = lay.field_outline(0.8, 0.8)
    assert left[:, 1].max() > fast[:, 1].max()


def test_an_uncertain_velocity_grows_the_person_over_the_stopping_time():
    """A tentative track beside the path, its velocity unknown (σ 1.5 m/s, as the tracker starts
    one): it could step in before the robot stops, so the robot slows. Known to stand (σ ≈ 0),
    the same person is passed."""
    room = wall_scan(6.0)
    unsure = person(1.4, 0.75, 0.0, 0.0, confirmed=False)
    unsure.covariance = np.diag([0.01, 0.01, 1.5 ** 2, 1.5 ** 2])
    sure = person(1.4, 0.75, 0.0, 0.0)
    sure.covariance = np.diag([1e-4, 1e-4, 1e-4, 1e-4])
    results = {}
    for name, track in (("unsure", unsure), ("sure", sure)):
        lay = layer()
        lay.on_scan(room, (0, 0, 0))
        lay.on_tracks([track], stamp=100.0)
        results[name] = lay.limit(0.8, 0.0, now=100.05, pose=(0, 0, 0))
    assert results["unsure"].action == "approach" and results["unsure"].v < 0.8
    assert results["sure"].action == "clear" and results["sure"].v == 0.8


def test_beside_a_person_standing_close_the_robot_may_creep_past_but_not_closer():
    """Someone standing 0.08 m from the body's side, the body inside their circle (radius,
    padding, 2 σ and the margin): creeping along, which goes no deeper, is allowed; turning
    towards them is refused. Before, the layer stopped the robot there for good."""
    room = wall_scan(6.0)
    beside = person(0.0, 0.25 + 0.08 + 0.25, 0.0, 0.0)
    beside.covariance = np.diag([1e-4, 1e-4, 1e-4, 1e-4])
    lay = layer()
    lay.on_scan(room, (0, 0, 0))
    lay.on_tracks([beside], stamp=100.0)
    creep = lay.limit(0.15, 0.0, now=100.05, pose=(0, 0, 0))
    assert creep.action == "clear" and creep.v == 0.15
    towards = lay.limit(0.15, 1.0, now=100.05, pose=(0, 0, 0))
    assert towards.action in ("approach", "stop") and towards.v < 0.15
    # the kernel itself: inside a circle, going straight on meets nothing, turning in does
    args = (np.array([0.0]), np.array([0.58]), np.zeros(1), np.zeros(1), np.array([0.40]), np.zeros(1))
    assert not fld.braking_meets_circles(*args, 0.15, 0.0, 1.0, 0.12, 3.0, 0.3, 0.25, 0.02)
    assert fld.braking_meets_circles(np.array([0.0]), np.array([0.58]), np.zeros(1), np.zeros(1),
                                     np.array([0.40]), np.zeros(1), 0.15, 1.0, 1.0, 0.12, 3.0,
                                     0.3, 0.25, 0.02)


def test_someone_faster_from_behind_lets_a_turn_away_through_and_stops_a_turn_towards():
    """A walker 0.75 m behind, 0.4 m to the right, at 1.3 m/s: they walk into the robot even if
    it stops, and neither braking nor the robot's top speed outruns them. Turning away and
    driving on keeps more room than standing (the escape the dev split's `overtaken` runs
    needed: the layer used to stop it); so does driving straight on, which meets them no
    sooner and no nearer than standing would (standing only waits to be walked into); turning
    towards them keeps less, and stops."""
    room = wall_scan(6.0)
    behind = person(-0.75, -0.4, 1.3, 0.0)
    behind.covariance = np.diag([1e-3, 1e-3, 1e-3, 1e-3])
    lay = layer()
    lay.on_scan(room, (0, 0, 0))
    lay.on_tracks([behind], stamp=100.0)
    away = lay.limit(0.8, 1.0, now=100.0, pose=(0, 0, 0), velocity=(0.3, 0.5))
    assert away.action != "stop" and away.v > 0.0
    on = lay.limit(0.8, 0.0, now=100.0, pose=(0, 0, 0), velocity=(0.3, 0.0))
    assert on.action != "stop" and on.v > 0.0
    towards = lay.limit(0.8, -1.0, now=100.0, pose=(0, 0, 0), velocity=(0.3, 0.0))
    assert towards.w == 0.0 and "straight only" in towards.reason, "the turn towards them refused"
    # the kernel: the least gap, standing, is less than turning away and keeping on
    args = (np.array([-0.75]), np.array([-0.4]), np.array([1.3]), np.zeros(1), np.array([0.45]))
    still = fld.least_gap(*args, 0.8, 1.0, 0.0, 0.12, 3.0, 0.3, 0.25, 0.02, 1.5)
    kept = fld.least_gap(*args, 0.8, 1.0, 1.0, 0.12, 1 / 1.5, 0.3, 0.25, 0.02, 1.5)
    assert kept > still + 0.05


def test_a_walker_who_would_walk_into_a_stopped_robot_is_no_wall_to_its_present_motion():
    """Turning left at 0.6 m/s, 0.8 rad/s, the back right corner swings towards someone 0.5 m
    behind and 0.5 m to the right. As a wall (no track, or a track of someone standing there,
    or walking off), their returns stop the robot: its present motion cannot stop before them.
    Walking in at 1.4 m/s, they would reach a stopped robot anyway: stopping is no refuge, so
    the check of the people decides, and lets the robot drive straight on away from them."""
    px, py = -0.5, -0.50
    a = np.linspace(0.0, 2 * math.pi, 60)
    scan = scan_of_points(px + 0.25 * np.cos(a), py + 0.25 * np.sin(a), fill=6.0)
    results = {}
    for name, tracks in (("none", []), ("in", [person(px, py, 1.4, 0.0)]),
                         ("standing", [person(px, py, 0.0, 0.0)]), ("off", [person(px, py, -1.4, 0.0)])):
        for t in tracks:
            t.covariance = np.diag([1e-3] * 4)
        lay = layer()
        lay.on_scan(scan, (0, 0, 0))
        lay.on_tracks(tracks, stamp=100.0)
        results[name] = lay.limit(0.8, 0.8, now=100.0, pose=(0, 0, 0), velocity=(0.6, 0.8))
    for name in ("none", "standing", "off"):
        assert results[name].action == "stop" and "present motion" in results[name].reason, name
    walked_in = results["in"]
    assert walked_in.action == "approach" and walked_in.v > 0.5 and walked_in.w == 0.0
    assert "straight only" in walked_in.reason
