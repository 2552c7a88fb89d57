"""Each tracker stage on constructed scans, and the tracker over time."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dompi.grid import OCCUPIED, OccupancyGrid
from dompi.deskew import beam_times
from dompi.msgs import Scan
from services.tracker.circle_fit import fit_circle
from services.tracker.params import CircleParams, SegmentationParams, StaticRejectionParams
from services.tracker.segmentation import beams_within, scan_points, segment
from services.tracker.static_rejection import MapFilter, is_wall, reject_static
from services.tracker.tracker import Tracker

BEAMS = 800
INC = 2 * math.pi / BEAMS
ANGLES = -math.pi + INC * np.arange(BEAMS)


def scan_of(circles=(), walls=(), noise=0.0, rng=None, stamp=0.0, dropouts=()) -> Scan:
    """Ranges from the origin (heading 0) to circles (x, y, r) and infinite lines x = c."""
    r = np.full(BEAMS, np.inf)
    dx, dy = np.cos(ANGLES), np.sin(ANGLES)
    for cx, cy, rad in circles:
        b = dx * cx + dy * cy
        disc = b * b - (cx * cx + cy * cy - rad * rad)
        t = np.where(disc >= 0, b - np.sqrt(np.maximum(disc, 0)), np.inf)
        r = np.minimum(r, np.where(t > 0, t, np.inf))
    for x_wall in walls:
        with np.errstate(divide="ignore"):
            t = np.where(dx > 1e-9, x_wall / dx, np.inf)
        r = np.minimum(r, t)
    r = np.where(r > 12.0, np.inf, r)
    if noise and rng is not None:
        r = r * (1 + noise * rng.normal(size=BEAMS))
    r[list(dropouts)] = np.inf
    return Scan(stamp=stamp, angle_min=-math.pi, angle_increment=INC, ranges=r.astype(np.float32),
                scan_time=0.1)


POSE = np.zeros(3)


def test_a_circle_at_known_distance_gives_its_centre_and_radius():
    scan = scan_of([(3.0, 1.0, 0.3)])
    segs = segment(scan, POSE, SegmentationParams())
    assert len(segs) == 1
    c = fit_circle(segs[0].points, (0.0, 0.0), CircleParams())
    assert math.hypot(c.x - 3.0, c.y - 1.0) < 0.02 and abs(c.radius - 0.3) < 0.02


def test_centre_is_placed_behind_the_visible_surface_when_the_arc_is_short():
    scan = scan_of([(9.0, 0.0, 0.3)])  # ~8 beams: too few for min_arc_points=20
    segs = segment(scan, POSE, SegmentationParams())
    c = fit_circle(segs[0].points, (0.0, 0.0), CircleParams(min_arc_points=20))
    assert not c.fitted
    assert abs(c.x - 9.0) < 0.05, "the centre must lie a radius behind the near surface"


def test_a_piece_of_wall_seen_at_a_grazing_angle_gives_a_circle_inside_the_wall():
    # four returns on the wall y = 1.15 about 4 m ahead, where the beams meet it at 16°: behind
    # them along the line of sight, the prior circle would stand 0.2 m out into the corridor
    pts = np.column_stack([np.linspace(4.0, 4.3, 4), np.full(4, 1.15)])
    c = fit_circle(pts, (0.0, 0.0), CircleParams())
    assert not c.fitted
    assert c.y - c.radius > 1.15 - 0.01, f"the circle stands {1.15 - (c.y - c.radius):.2f} m out"


def test_a_half_hidden_arc_puts_the_prior_circle_where_the_body_is():
    # the visible third of a body's near side, off to one side of the line of sight (the rest
    # hidden): its centre lies along the arc's own normal, not behind the nearest return
    a = np.radians(np.linspace(120.0, 160.0, 5))
    pts = np.column_stack([3.0 + 0.25 * np.cos(a), 0.25 * np.sin(a)])
    c = fit_circle(pts, (0.0, 0.0), CircleParams(prior_radius_m=0.25, min_arc_points=20))
    assert not c.fitted
    assert math.hypot(c.x - 3.0, c.y) < 0.02


def test_adaptive_breakpoints_split_two_people_but_not_one_with_a_dropout():
    apart = scan_of([(3.0, 0.5, 0.3), (3.0, -0.5, 0.3)])
    assert len(segment(apart, POSE, SegmentationParams())) == 2
    mid = int(round((0.0 + math.pi) / INC))
    one = scan_of([(3.0, 0.0, 0.3)], dropouts=[mid])
    assert len(segment(one, POSE, SegmentationParams())) == 1, "a dropout must not split a person"


def test_two_people_abreast_far_out_with_two_empty_beams_between_them_are_two_segments():
    """0.19 m between two bodies 9 m out: two beams see nothing between them, and their edge
    returns lie 0.2 m apart, under the 0.37 m the range noise allows there. Tolerating two
    missing beams joined them (and the row of five, a wall) until they came within 8 m."""
    pair = scan_of([(9.0, 0.395, 0.26), (9.0, -0.315, 0.26)])
    hits = np.flatnonzero(np.isfinite(pair.ranges))
    between = np.diff(hits) - 1
    assert sorted(between[between > 0]) == [2]                     # the case: two empty beams
    assert len(segment(pair, POSE, SegmentationParams())) == 2
    row = scan_of([(9.0, 0.04 + 0.71 * k, 0.26) for k in (-2, -1, 0, 1, 2)])
    segs = segment(row, POSE, SegmentationParams())
    assert len(reject_static(segs, StaticRejectionParams(), None)) == 5


def test_a_person_split_by_two_dropouts_in_a_row_is_still_one_detection():
    mid = int(round((0.0 + math.pi) / INC))
    one = scan_of([(3.0, 0.0, 0.3)], dropouts=[mid, mid + 1])
    assert len(segment(one, POSE, SegmentationParams())) == 2      # split by the gap ...
    circles = Tracker().detect(one, POSE)
    assert len(circles) == 1                                       # ... and fitted as one body
    assert math.hypot(circles[0].x - 3.0, circles[0].y) < 0.05


def test_occlusion_flags_mark_a_partly_hidden_body():
    scan = scan_of([(2.0, 0.25, 0.2), (4.0, -0.1, 0.3)])
    segs = sorted(segment(scan, POSE, SegmentationParams()), key=lambda s: s.ranges.mean())
    near, far = segs
    assert not (near.occluded_start or near.occluded_end)
    assert far.occluded_start or far.occluded_end


def test_a_wall_running_on_past_the_range_cut_is_no_segment_at_all():
    # the wall x = 4 is hit from 4 m out to the lidar's 12 m: cut at 10 m its end would be the
    # cut's, sliding along the wall as the robot moves, so it is left out whole
    scene = scan_of([(3.0, 0.0, 0.3)], walls=[4.0])
    cut = segment(scene, POSE, SegmentationParams(max_range_m=10.0))
    assert len(cut) == 1 and cut[0].ranges.max() < 3.5, "only the body in front of the wall"
    assert len(segment(scene, POSE, SegmentationParams(max_range_m=12.5))) >= 2, "wall inside"


def test_walls_are_rejected_and_people_are_not():
    p = StaticRejectionParams()
    wall = segment(scan_of(walls=[4.0]), POSE, SegmentationParams(max_range_m=12.5))
    assert wall and all(is_wall(s, p) for s in wall)
    person = segment(scan_of([(3.0, 0.0, 0.3)]), POSE, SegmentationParams())
    assert not is_wall(person[0], p)


def _noisy_segment(ranges_of, angles, rng):
    """A segment of the beams at ``angles`` with 1 % range noise, as the A2's (and the sim's)."""
    from services.tracker.segmentation import Segment

    r = ranges_of(angles) * (1 + 0.01 * rng.normal(size=len(angles)))
    pts = np.column_stack([r * np.cos(angles), r * np.sin(angles)])
    return Segment(pts, r, np.arange(len(angles)), False, False)


def test_a_box_face_is_a_wall_at_any_range_its_noise_allows_people_are_not():
    """A 1 m face seen face-on 3.5 and 5 m away, with the range noise: straight only within
    the noise (3.5–5 cm), so the fixed 15 mm test alone took it for a body. One person, or two
    side by side (1.2 m across), at the same ranges and noise, are no wall."""
    p = StaticRejectionParams()
    rng = np.random.default_rng(3)
    for d in (3.5, 5.0):
        face = lambda a, d=d: d / np.cos(a)
        angles = np.arange(-math.atan(0.5 / d), math.atan(0.5 / d), INC)
        assert all(is_wall(_noisy_segment(face, angles, rng), p) for _ in range(20)), d
        for centres in ([(d, 0.0)], [(d, -0.3), (d, 0.3)]):
            def body(a, centres=centres):
                out = np.full(len(a), np.inf)
                for cx, cy in centres:
                    b = np.cos(a) * cx + np.sin(a) * cy
                    disc = b * b - (cx * cx + cy * cy - 0.09)
                    out = np.minimum(out, np.where(disc >= 0, b - np.sqrt(np.maximum(disc, 0)), np.inf))
                return out
            wide = math.asin(min(1.0, 0.3 / math.hypot(*centres[-1]))) + abs(math.atan2(centres[-1][1], d))
            angles = np.arange(-wide, wide, INC)
            angles = angles[np.isfinite(body(angles))]
            assert not any(is_wall(_noisy_segment(body, angles, rng), p) for _ in range(20)), (d, centres)


def test_points_on_the_static_map_are_the_map():
    grid = OccupancyGrid(-1.0, -3.0, 0.05, np.zeros((120, 200), np.uint8))
    grid.data[:, 99:101] = OCCUPIED  # the wall at x = 4 m is on the map
    scan = scan_of([(2.5, 0.0, 0.3)], walls=[4.0])
    segs = segment(scan, POSE, SegmentationParams())
    kept = reject_static(segs, StaticRejectionParams(max_extent_m=100.0), MapFilter(grid))
    assert len(kept) == 1 and abs(kept[0].points[:, 0].mean() - 2.3) < 0.2


def run_tracker(frames, tracker=None, noise=0.01, seed=0):
    rng = np.random.default_rng(seed)
    tracker = tracker or Tracker()
    out = []
    for k, circles in enumerate(frames):
        out.append(tracker.update(scan_of(circles, noise=noise, rng=rng, stamp=0.1 * k), POSE))
    return out


def test_a_walking_person_is_confirmed_with_the_right_velocity():
    frames = [[(4.0, -2.0 + 0.1 * k, 0.3)] for k in range(20)]  # 1.0 m/s along +y
    history = run_tracker(frames)
    assert not any(t.confirmed for t in history[1]), "one scan is not enough to confirm"
    final = history[-1]
    assert len(final) == 1 and final[0].confirmed
    t = final[0]
    assert math.hypot(t.vx, t.vy - 1.0) < 0.1, (t.vx, t.vy)
    assert np.all(np.linalg.eigvalsh(t.covariance) > 0), "covariance must be positive definite"


def test_someone_a_spinning_head_passed_before_the_stamp_is_tracked_to_where_they_are_at_it():
    # a clockwise head starting straight ahead (index 400) reaches the right front first:
    # someone walking across there at 1.2 m/s is measured 0.09–0.1 s before each scan's stamp,
    # 11–12 cm short of where they are at it. Folded in at their own time, the track published
    # at the stamp is where they are; folded in at the stamp, as for a scan taken at one
    # instant, it lags by those centimetres
    step = -0.1 / BEAMS
    start, speed = -3.2, 1.2

    def swept(k):
        stamp = 0.1 * (k + 1)
        scan = Scan(stamp=stamp, ranges=np.zeros(BEAMS, np.float32), scan_time=0.1,
                    time_increment=step, first_beam=400)
        times = beam_times(scan)
        dx, dy = np.cos(ANGLES), np.sin(ANGLES)
        cy = start + speed * times                    # where they were as each beam went out
        b = dx * 4.0 + dy * cy
        disc = b * b - (16.0 + cy * cy - 0.09)
        r = np.where(disc >= 0, b - np.sqrt(np.maximum(disc, 0)), np.inf)
        r = np.where((r > 0) & (r < 12.0), r, np.inf)
        return dataclasses.replace(scan, ranges=r.astype(np.float32)), times, start + speed * stamp

    timed, untimed = Tracker(), Tracker()
    for k in range(25):
        scan, times, y_now = swept(k)
        a = timed.update(scan, POSE, scan.stamp, beam_times=times)
        b = untimed.update(scan, POSE, scan.stamp)
    assert len(a) == 1 and len(b) == 1 and a[0].confirmed
    assert abs(a[0].y - y_now) < 0.03, (a[0].y, y_now)
    assert y_now - b[0].y > 0.09, (b[0].y, y_now)
    assert abs(a[0].vy - speed) < 0.1


def test_two_close_people_stay_two_tracks_with_their_ids():
    frames = [[(4.0, 0.6 - 0.05 * k, 0.3), (4.0, -0.6 + 0.05 * k, 0.3)] for k in range(8)]
    history = run_tracker(frames, noise=0.005)
    ids = {t.id for t in history[-1] if t.confirmed}
    assert len(ids) == 2
    # the one coming from +y is still the one at larger y
    top = max(history[-1], key=lambda t: t.y)
    first_top = max([t for t in history[3] if t.confirmed], key=lambda t: t.y)
    assert top.id == first_top.id


def test_a_person_who_stops_keeps_their_id_and_is_not_reported_moving():
    frames = [[(4.0, -1.0 + 0.1 * k, 0.3)] for k in range(10)]
    frames += [[(4.0, -0.1, 0.3)] for _ in range(30)]
    history = run_tracker(frames)
    assert len({t.id for frame in history[3:] for t in frame}) == 1
    final = history[-1][0]
    assert (final.vx, final.vy) == (0.0, 0.0)


@pytest.mark.parametrize("seed", range(4))
def test_a_walker_who_turns_sharply_keeps_their_id_and_their_new_course(seed):
    # across the robot's front 7 m out at 1.4 m/s, then straight at it: a velocity change of
    # 2 m/s between two scans walks them out of a gate sized for steady walking within two
    # scans; the track must take the new course, not coast on along the old one while a new
    # track starts on them from standing
    turn, step = 15, 0.14
    frames = [[(7.0, -1.5 + step * k, 0.25)] for k in range(turn + 1)]
    y = -1.5 + step * turn
    frames += [[(7.0 - step * k, y, 0.25)] for k in range(1, 16)]
    history = run_tracker(frames, seed=seed)
    assert len({t.id for frame in history[3:] for t in frame if t.confirmed}) == 1
    t = history[turn + 5][0]                        # half a second after the turn
    assert t.vx < -0.9 and abs(t.vy) < 0.5, (t.vx, t.vy)


def test_someone_just_behind_a_walker_who_vanishes_is_not_taken_for_them():
    # a walker at 1.2 m/s goes out of sight; the next thing near is someone standing 0.35 m
    # back along their course (people in single file seen as one, a follower): outside the
    # walker's gate and inside the stop-or-turn pass's reach, but behind where the walker was
    # last measured, so not them
    frames = [[(4.0, -1.5 + 0.12 * k, 0.25)] for k in range(15)]
    y_last = -1.5 + 0.12 * 14
    frames += [[(4.0, y_last - 0.35, 0.25)] for _ in range(6)]
    history = run_tracker(frames)
    walker = history[14][0].id
    assert all(t.id != walker for t in history[-1] if abs(t.y - (y_last - 0.35)) < 0.2)


def test_a_track_never_jumps_to_someone_farther_than_anyone_walks_in_a_scan():
    # someone standing goes out of sight as someone else, 0.9 m to the side, comes into view
    # half hidden behind something nearer: a half-hidden body's centre is so uncertain that
    # the χ² gate reaches a metre, but 0.9 m in 0.1 s is 9 m/s. Taken, the standing track slid
    # over to them, published walking at up to 0.9 m/s, and took their id
    first = [[(6.0, 0.0, 0.25)] for _ in range(6)]
    second = [[(3.0, 0.38, 0.12), (6.0, 0.9, 0.25)] for _ in range(12)]
    history = run_tracker(first + second)
    standing = [t.id for t in history[5] if t.confirmed]
    assert len(standing) == 1
    near_b = [t for t in history[-1] if t.confirmed and abs(t.x - 6.0) < 0.4 and abs(t.y - 0.9) < 0.4]
    assert near_b and near_b[0].id != standing[0]
    for frame in history:
        assert all(math.hypot(t.vx, t.vy) < 0.5 for t in frame if t.confirmed and t.x > 5.0), \
            [(t.id, t.vx, t.vy) for t in frame]


def test_a_track_coasts_then_dies():
    frames = [[(4.0, -1.0 + 0.1 * k, 0.3)] for k in range(10)] + [[] for _ in range(15)]
    history = run_tracker(frames, noise=0.0)
    assert history[12] and history[12][0].id == history[9][0].id, "coasting keeps the track"
    assert history[-1] == [], "after max_coast_s without a hit the track is deleted"


def test_a_walker_hidden_behind_someone_keeps_their_id_and_course():
    # 1.4 m/s across 5 m out, behind someone standing 2 m out (radius 0.5): hidden for 1.3 s,
    # longer than a track coasts unseen. Predicted on behind them, the track is theirs again
    # when they step out, moving all along; a new track would start from standing
    frames = [[(2.0, 0.0, 0.5), (5.0, -3.0 + 0.14 * k, 0.25)] for k in range(45)]
    history = run_tracker(frames)
    walker = [[t for t in frame if t.confirmed and abs(t.x - 5.0) < 0.6] for frame in history]
    assert len({t.id for frame in walker[3:] for t in frame}) == 1
    # unseen from y ≈ 0.2 to 1.3 (scans 23-31): predicted on, and moving
    assert all(walker[k] and walker[k][0].vy > 1.2 for k in range(23, 30)), "predicted on, moving"
    assert walker[40] and abs(walker[40][0].vy - 1.4) < 0.15


def test_something_standing_that_goes_out_of_sight_is_dropped_as_before():
    # hidden or not, a body never seen to move is not kept on unseen past max_coast_s
    frames = [[(5.0, 0.0, 0.25)] for _ in range(15)] + [[(2.0, 0.0, 0.5)] for _ in range(15)]
    history = run_tracker(frames)
    assert any(abs(t.x - 5.0) < 0.3 for t in history[20]), "coasting unseen a while"
    assert not any(abs(t.x - 5.0) < 0.3 for t in history[-1])


def test_no_detections_and_garbage_scans_do_not_crash():
    tracker = Tracker()
    assert tracker.update(scan_of([]), POSE) == []
    weird = Scan(stamp=1.0, angle_min=-math.pi, angle_increment=INC,
                 ranges=np.full(BEAMS, 0.2, np.float32), scan_time=0.1)
    assert isinstance(tracker.update(weird, POSE), list)


def test_a_body_that_stands_where_it_was_always_hit_never_gets_a_velocity():
    """Without a map, a round thing standing where it was always hit (never seen through) is
    structure, or a person standing: its track stands still whatever its fit's jitter says."""
    tracker = Tracker()
    frames = [[(4.0, 0.0, 0.3)] for _ in range(40)]
    history = run_tracker(frames, tracker=tracker, noise=0.02)
    assert all(t.vx == 0.0 and t.vy == 0.0 for frame in history for t in frame)
    assert tracker.memory.ready and tracker.memory.is_static(np.array([[3.72, 0.0], [3.75, 0.1]]))


def test_a_person_walking_through_where_the_scans_saw_free_space_is_tracked_moving():
    frames = [[(4.0, 2.0, 0.2)] for _ in range(20)]                    # a pillar
    frames += [[(4.0, 2.0, 0.2), (3.0, -2.0 + 0.1 * k, 0.3)] for k in range(20)]   # and a walker
    history = run_tracker(frames)
    movers = [t for t in history[-1] if t.confirmed and t.vy > 0.7]
    assert len(movers) == 1 and abs(movers[0].x - 3.0) < 0.2
    pillar = [t for t in history[-1] if math.hypot(t.x - 4.0, t.y - 2.0) < 0.5]
    assert all(t.vx == 0.0 and t.vy == 0.0 for t in pillar), "the pillar stands"
    # and it is said to be structure (a planner may go round it), the walker is not
    assert len(pillar) == 1 and pillar[0].structure
    assert not any(t.structure for frame in history[20:] for t in frame if t.vy > 0.7)


def test_the_beams_within_a_bearing_are_those_scan_points_puts_there():
    """beams_within inverts scan_points' angle grid: round a whole revolution's seam, and none
    outside a partial scan's field of view."""
    whole = Scan(stamp=0.0, angle_min=-math.pi, angle_increment=2 * math.pi / 720,
                 ranges=np.full(720, 5.0, np.float32))
    pts, _, _ = scan_points(whole, (0.0, 0.0, 0.0))
    bearings = np.arctan2(pts[:, 1], pts[:, 0])
    for b in (0.3, math.pi - 0.004, -math.pi + 0.001):
        beams = beams_within(whole, b, 0.05)
        off = np.abs((bearings[beams] - b + math.pi) % (2 * math.pi) - math.pi)
        assert len(beams) >= 11 and off.max() <= 0.05 + 1e-9
        rest = np.setdiff1d(np.arange(720), beams)
        assert (np.abs((bearings[rest] - b + math.pi) % (2 * math.pi) - math.pi) > 0.05 - 1e-9).all()
    assert set(beams_within(whole, math.pi, 0.01)) >= {0, 719}      # across the seam
    front = Scan(stamp=0.0, angle_min=-1.0, angle_increment=0.01, ranges=np.full(201, 5.0, np.float32))
    assert len(beams_within(front, math.pi, 0.1)) == 0             # behind a 2 rad field of view
    assert list(beams_within(front, 0.0, 0.001)) == [100]          # the nearest beam, at least
