"""Which side to pass people on: the reference path shifted sideways, clear of where they walk.

MPPI's path critics pull every rollout towards the reference path. A person walking down that
path turns the pull into a pull towards them, and a 2.5 s horizon is too short to find the way
round a group walking abreast: the robot stops in their way. So before each cycle the path ahead
(``lookahead_m``) is tried at lateral offsets, each ramping in from where the robot is now at
most ``max_slope`` m sideways per metre, and checked against the map (the costmap's distance
field) and against every track walked on at constant velocity to when the robot, driving that
candidate's own length, would be there (± ``time_window_s``). The critics get the free offset
nearest the path, with a cost on switching sides. Where none is free (a group abreast too near
to go round gently), the offsets are tried ramping in at ``steep_slope``, then driven at
``steep_speed_mps`` with no pace to slow it; if none is free either, the one with the most room
to people among those the map leaves room for. Without people near, the path is as given.

Only people along the path count for the side (standing, walking towards the robot or ahead of
it, coming from behind): one walking across it is passed by waiting. For that, the pace: the
fastest of ``paces_mps`` at which the chosen path meets nobody, crossers included, caps this
cycle's speed, so the robot slows for someone who will cross its path 4 s from now, before the
2.5 s horizon could see them; with ``wait_for_crossers``, a crosser met even at the slowest pace
makes it 0: the robot waits (and the planner may back off) instead of creeping into them.
But not on its way to a side where someone walking along the path would meet it standing
(within ``refuge_horizon_s``): there waiting is no refuge, and the pace is the fastest.
Someone walking down the path towards the robot is also predicted following it round its bends
(``follow_deg``, ``follow_lateral_m``): a constant velocity says that one coming round a corner
walks on into the wall, and the robot meets them on the wrong side. Like
a driver's lane choice in front of Nav2's controller: the local planner still decides every
command; this only says which side of the people the path runs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

NEAR_EXTRA_M = 4.0   # people this far beyond the look-ahead may still walk into it
WALK_ON_STARTS_S = (0.0, 1.0, 2.0, 3.0, 4.0)   # when someone standing may walk on (resume.py)
SETTLED_M = 0.3      # the robot this near the side chosen is on it
WALL_M = 1.0         # structure this long along the path bounds the passage it runs in
REFUGE_STEP_S = 0.2  # how finely standing still is judged over refuge_horizon_s


def _along(tr, x: float, y: float, along: np.ndarray) -> tuple[float, float]:
    """Where someone is along the path from the robot (> 0: ahead) and how fast they walk along
    it (> 0: the robot's way)."""
    return ((tr.x - x) * along[0] + (tr.y - y) * along[1],
            tr.vx * along[0] + tr.vy * along[1])


def _oncoming(tr, x: float, y: float, along: np.ndarray, moving_mps: float) -> bool:
    """Ahead of the robot and walking towards it."""
    where, speed = _along(tr, x, y, along)
    return where > 0.0 and speed < -moving_mps


def _catching_up(tr, x: float, y: float, along: np.ndarray) -> bool:
    """Behind the robot and walking its way: slowing down only lets them reach it sooner."""
    where, speed = _along(tr, x, y, along)
    return where < 0.0 and speed > 0.0


CHUNK = 8            # path points whose room to a walk is bounded at once (_room_along_walks)
SLACK_M = 1e-6       # what those bounds leave to rounding: they skip only what lowers nothing


@njit(cache=True)
def _walker_at(x, y, bvx, bvy, avx, avy, start, tau):
    """Where a walk (at the first velocity until ``start``, at the second after it) is at
    ``tau``; from now (``start`` 0) the same position without the change."""
    if start == 0.0:
        return x + avx * tau, y + avy * tau
    first = min(tau, start)
    then = max(tau - start, 0.0)
    return x + bvx * first + avx * then, y + bvy * first + avy * then


@njit(cache=True)
def _room_along_walks(pts, times, offsets, walks, worst):
    """Lower ``worst`` (per candidate) to the least room to each walk: a row (x, y, vx, vy,
    then vx, then vy, from s, need) walks at the first velocity until ``from`` and at the
    second after it; room is the distance at each point (C×N) and time (``times`` C×N give or
    take each of ``offsets``, none before now) less need. The nearest is found by squared
    distance and only its length taken, once per candidate. Points go by ``CHUNK``: a chunk
    whose box is further from the box the walk covers over its times than the nearest point
    yet, or than what would lower ``worst``, is skipped (most are); ties go to the first point,
    as in one pass over them all."""
    C, N, J = pts.shape[0], pts.shape[1], offsets.shape[0]
    Q = (N + CHUNK - 1) // CHUNK
    early, late = offsets.min(), offsets.max()
    box = np.empty((C, Q, 6))        # per chunk: least and most x, y, and the times' span
    for c in range(C):
        for q in range(Q):
            x0, x1, y0, y1, t0, t1 = np.inf, -np.inf, np.inf, -np.inf, np.inf, -np.inf
            for n in range(q * CHUNK, min(N, (q + 1) * CHUNK)):
                x0, x1 = min(x0, pts[c, n, 0]), max(x1, pts[c, n, 0])
                y0, y1 = min(y0, pts[c, n, 1]), max(y1, pts[c, n, 1])
                t0, t1 = min(t0, times[c, n]), max(t1, times[c, n])
            box[c, q, 0], box[c, q, 1], box[c, q, 2], box[c, q, 3] = x0, x1, y0, y1
            box[c, q, 4], box[c, q, 5] = max(t0 + early, 0.0), max(t1 + late, 0.0)
    gaps = np.empty(Q)
    for f in range(walks.shape[0]):
        x, y, bvx, bvy, avx, avy, start, need = walks[f]
        for c in range(C):
            limit = worst[c] + need          # a point further than this lowers nothing
            if not limit >= 0.0:
                continue
            first, first_gap = 0, np.inf
            for q in range(Q):
                lo, hi = box[c, q, 4], box[c, q, 5]
                ax, ay = _walker_at(x, y, bvx, bvy, avx, avy, start, lo)
                bx_, by_ = _walker_at(x, y, bvx, bvy, avx, avy, start, hi)
                wx0, wx1, wy0, wy1 = min(ax, bx_), max(ax, bx_), min(ay, by_), max(ay, by_)
                if lo < start < hi:          # the walk turns inside the span: its corner too
                    kx, ky = _walker_at(x, y, bvx, bvy, avx, avy, start, start)
                    wx0, wx1, wy0, wy1 = min(wx0, kx), max(wx1, kx), min(wy0, ky), max(wy1, ky)
                gx = max(wx0 - box[c, q, 1], box[c, q, 0] - wx1, 0.0)
                gy = max(wy0 - box[c, q, 3], box[c, q, 2] - wy1, 0.0)
                gaps[q] = gx * gx + gy * gy
                if gaps[q] < first_gap:
                    first, first_gap = q, gaps[q]
            best, at, bx, by = np.inf, 0, 0.0, 0.0
            for i in range(Q):
                q = first if i == 0 else (i - 1 if i - 1 < first else i)   # the nearest chunk first
                reach = min(math.sqrt(best), limit) + SLACK_M
                if gaps[q] > reach * reach:
                    continue
                for n in range(q * CHUNK, min(N, (q + 1) * CHUNK)):
                    qx, qy = pts[c, n, 0], pts[c, n, 1]
                    for j in range(J):
                        tau = max(times[c, n] + offsets[j], 0.0)
                        px, py = _walker_at(x, y, bvx, bvy, avx, avy, start, tau)
                        dx, dy = qx - px, qy - py
                        d2 = dx * dx + dy * dy
                        if d2 < best or (d2 == best and n * J + j < at):
                            best, at, bx, by = d2, n * J + j, dx, dy
            _lower(worst, c, best, bx, by, need)


@njit(cache=True, error_model="numpy")    # a zero-length segment's slope: inf, never read
def _walk_round(s, xy, normal, tx, ty, start, lateral, speed, times, offsets):
    """Where someone walking the path backwards (from arc length ``start``, at ``lateral`` off
    it, at ``speed``) is at each of ``times`` (C×N) give or take ``offsets`` (J): C×N×J each of
    x and y. Past the path's start they walk on backwards along its first direction (tx, ty).
    The path's points and normals at an arc length are np.interp's along ``s``, in NumPy's
    arithmetic: the same segment (the last knot at or before it), the same slopes, the same
    fall-back to the segment's far end where that gives NaN."""
    C, N, J, K = times.shape[0], times.shape[1], offsets.shape[0], s.shape[0]
    fp = np.empty((4, K))        # x, y of the points, then of the normals, along the path
    fp[0], fp[1], fp[2], fp[3] = xy[:, 0], xy[:, 1], normal[:, 0], normal[:, 1]
    slopes = np.empty((4, K - 1))
    for q in range(4):
        for k in range(K - 1):
            slopes[q, k] = (fp[q, k + 1] - fp[q, k]) / (s[k + 1] - s[k])
    px, py = np.empty((C, N, J)), np.empty((C, N, J))
    at_ = np.empty(4)
    k = 0
    for c in range(C):
        for j in range(J):
            for n in range(N):      # along a candidate the arc length moves a little a step
                at = start - speed * max(times[c, n] + offsets[j], 0.0)   # arc length
                x, past = max(at, 0.0), min(at, 0.0)
                if x > s[K - 1]:
                    k = K
                elif x < s[0]:
                    k = -1
                else:                   # walked to from the last one
                    k = min(max(k, 0), K - 1)
                    while k > 0 and s[k] > x:
                        k -= 1
                    while k + 1 < K and s[k + 1] <= x:
                        k += 1
                for q in range(4):
                    if k < 0:
                        v = fp[q, 0]
                    elif k >= K - 1:
                        v = fp[q, K - 1]
                    elif s[k] == x:
                        v = fp[q, k]
                    else:
                        v = slopes[q, k] * (x - s[k]) + fp[q, k]
                        if v != v:
                            v = slopes[q, k] * (x - s[k + 1]) + fp[q, k + 1]
                            if v != v and fp[q, k] == fp[q, k + 1]:
                                v = fp[q, k]
                    at_[q] = v
                px[c, n, j] = at_[0] + lateral * at_[2] + past * tx
                py[c, n, j] = at_[1] + lateral * at_[3] + past * ty
    return px, py


@njit(cache=True)
def _room_along_paths(pts, px, py, need, worst):
    """The same for walks given as positions (W×C×N×J each) with their needs (W)."""
    for f in range(px.shape[0]):
        for c in range(pts.shape[0]):
            best, bx, by = np.inf, 0.0, 0.0
            for n in range(pts.shape[1]):
                qx, qy = pts[c, n, 0], pts[c, n, 1]
                for j in range(px.shape[3]):
                    dx, dy = qx - px[f, c, n, j], qy - py[f, c, n, j]
                    d2 = dx * dx + dy * dy
                    if d2 < best:
                        best, bx, by = d2, dx, dy
            _lower(worst, c, best, bx, by, need[f])


@njit(cache=True)
def _lower(worst, c, best, bx, by, need):
    """Lower candidate ``c``'s ``worst`` to the room at its nearest point (squared distance
    ``best``, offset (bx, by)) to a body that needs ``need``; nothing when it had no points."""
    if best < np.inf:
        d = math.hypot(bx, by) - need
        if d < worst[c]:
            worst[c] = d


@njit(cache=True)
def _arc(pts):
    """How far along each candidate (C×N×2) each point is from its start (C×N; a steep ramp
    is longer), summed point by point: over a speed, when the robot passes it."""
    C, N = pts.shape[0], pts.shape[1]
    out = np.empty((C, N))
    for c in range(C):
        s = 0.0
        for n in range(N):
            if n > 0:
                s += math.hypot(pts[c, n, 0] - pts[c, n - 1, 0], pts[c, n, 1] - pts[c, n - 1, 1])
            out[c, n] = s
    return out


@njit(cache=True)
def _map_room(pts, distance, ox, oy, resolution, need):
    """The distance field at each point (C×N×2, the cell it falls in; infinite off the map)
    less ``need``, in the field's precision."""
    n_r, n_c = distance.shape
    out = np.empty(pts.shape[:2], dtype=distance.dtype)
    for i in range(pts.shape[0]):
        for j in range(pts.shape[1]):
            c = np.int64((pts[i, j, 0] - ox) / resolution)
            r = np.int64((pts[i, j, 1] - oy) / resolution)
            out[i, j] = distance[r, c] - need if 0 <= r < n_r and 0 <= c < n_c else np.inf
    return out


@njit(cache=True)
def _passage(wall, run, zero):
    """Per offset and path point (C×N), inside the passage of offset ``zero``: walls are the
    runs of ``wall`` at least ``run`` points long along the path (scipy's binary opening, as
    one pass); going out from ``zero`` either way, past any wall on the path itself (a box it
    runs through), the free stretch up to the next wall: what lies beyond is another passage."""
    C, N = wall.shape
    solid = np.zeros_like(wall)
    for c in range(C):
        n = 0
        while n < N:
            end = n
            while end < N and wall[c, end]:
                end += 1
            if end - n >= run:
                solid[c, n:end] = True
            n = end + 1
    out = np.zeros_like(wall)
    for n in range(N):
        for step in (1, -1):
            seen, ended = False, False
            c = zero
            while 0 <= c < C:
                free = not solid[c, n]
                seen = seen or free
                ended = ended or (seen and not free)
                if free and not ended:
                    out[c, n] = True
                c += step
    return out


@njit(cache=True)
def _ramps(offsets, e0, s, slope, xy, normal, corridor):
    """Each offset (C, sorted) ramped in from the robot's ``e0`` at ``slope`` along the path
    (points ``xy``, arc length ``s``, normals): the ramps' lengths (C), the points (C×N×2), and
    whether every point stays inside the ``corridor`` (C×N, judged at the nearest offset)."""
    C, N = offsets.shape[0], s.shape[0]
    ramp = np.empty(C)
    pts = np.empty((C, N, 2))
    inside = np.ones(C, dtype=np.bool_)
    for c in range(C):
        o = offsets[c]
        ramp[c] = max(abs(o - e0) / slope, 0.5)
        for n in range(N):
            lateral = o + (e0 - o) * min(max(1.0 - s[n] / ramp[c], 0.0), 1.0)
            pts[c, n, 0] = xy[n, 0] + lateral * normal[n, 0]
            pts[c, n, 1] = xy[n, 1] + lateral * normal[n, 1]
            if lateral == o:        # on the offset itself (past the ramp): its own row
                nearest = c
            else:
                i = min(max(np.searchsorted(offsets, lateral), 1), C - 1)
                nearest = i - 1 if lateral - offsets[i - 1] < offsets[i] - lateral else i
            if not corridor[nearest, n]:
                inside[c] = False
    return ramp, pts, inside


class LaneShift:
    def __init__(self, params, half_width_m: float):
        self.p = params
        self.half_width = half_width_m
        self.offset = 0.0
        self.pace = None          # the top speed this cycle (m/s), None for no cap
        self.last_margin = None   # per candidate tried (steep ones after), the room (m): for tests
        self._offsets = np.linspace(-params.time_window_s, params.time_window_s, 5)   # s, about each pass
        self._route = None        # this cycle's path ahead: points, arc length, normals, tangents
        self._nearest_i = {}      # per track (by id) this cycle: the path point nearest them
        self._followed = {}       # ... and where on the path someone walking down it is (_follow)
        # fine near the path (passing someone standing in a passage), twice as coarse further
        # out (round the end of a group)
        fine = min(params.fine_within_m, params.max_offset_m)
        o = np.concatenate([np.arange(0.0, fine + 1e-9, params.step_m),
                            np.arange(fine + 2 * params.step_m, params.max_offset_m + 1e-9, 2 * params.step_m)])
        self.candidates = np.round(np.concatenate([-o[:0:-1], o]), 9)   # symmetric, 0 included

    @property
    def reach_m(self) -> float:
        """How much path ahead the lane wants: the look-ahead and where people near it walk."""
        return self.p.lookahead_m + NEAR_EXTRA_M

    def reset(self) -> None:
        self.offset = 0.0
        self.pace = None

    def shift(self, ahead: np.ndarray, pose, tracks, distance, origin, resolution,
              walking_on=()) -> np.ndarray:
        """The path ahead (N×3, from the point nearest the robot), shifted; same shape.
        ``pose``: (x, y), or (x, y, θ) for the heading to count in reaching a side.
        ``walking_on``: people standing who may walk on (resume.py), as if they did; they
        choose the side even when their walk would cross the path: pass behind them."""
        p = self.p
        if len(ahead) < 3:
            return ahead
        x, y = float(pose[0]), float(pose[1])
        xy = ahead[:, :2].astype(np.float64)
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
        h = ahead[:, 2].astype(np.float64)
        normal = np.column_stack([-np.sin(h), np.cos(h)])
        self._route = (xy, s, normal, np.column_stack([np.cos(h), np.sin(h)]))
        self._nearest_i, self._followed = {}, {}   # this cycle's, for this cycle's path
        along = self._route[3][0]     # the path's direction here, not the ramp's
        within = [t for t in tracks if math.hypot(t.x - x, t.y - y) <= p.lookahead_m + NEAR_EXTRA_M]
        walking_on = [t for t in walking_on if math.hypot(t.x - x, t.y - y) <= p.lookahead_m + NEAR_EXTRA_M]
        self._find_nearest([*within, *walking_on])
        crossing = [t for t in within if self._crossing(t, xy, h)]
        near = [t for t in within if not any(t is c for c in crossing)]
        e0 = float((np.array([x, y]) - xy[0]) @ normal[0])   # the robot's offset now
        keep = s <= p.lookahead_m
        if not near and not walking_on:
            self.offset = 0.0
            self.pace = self._pace(xy[keep], tracks, x, y, along, crossers=crossing)
            return ahead
        corridor = self._corridor(xy[keep], normal[keep], distance, origin, resolution)
        args = (xy[keep], s[keep], normal[keep], e0, distance, origin, resolution, corridor)
        # no side free at the usual slope (a group walking abreast too near to go round
        # gently): the same sides reached steeply, the robot nearly stepping sideways, and
        # then as fast as it may drive; where none is free either, the most room of them all
        tried = [(p.max_slope, p.plan_speed_mps)]
        if p.steep_slope > p.max_slope:
            tried += [(p.steep_slope, p.plan_speed_mps), (p.steep_slope, p.steep_speed_mps)]
        sides, geometry = [], {}
        for slope, speed in tried:
            if slope not in geometry:    # the steep sides at either speed are the same sides
                geometry[slope] = self._sides(slope, *args)
            ramp, pts, static, arc = geometry[slope]
            sides.append((ramp, pts, static, arc, self._room_to_people(pts, arc, near, walking_on, speed)))
            if (np.minimum(static, sides[-1][4]) >= 0.0).any():
                break
        # the points and arc lengths stay per side (only the chosen one's are wanted)
        ramp, static, people = (np.concatenate([side[i] for side in sides]) for i in (0, 2, 4))
        offsets = np.resize(self.candidates, len(ramp))
        self.last_margin = margin = np.minimum(static, people)
        free = margin >= 0.0
        switch = p.switch_cost * np.abs(offsets - self.offset)
        squeeze = not free.any()
        if not squeeze:
            # what a side costs: how far it is from the path, how far the robot must go to
            # get there, and (a little) leaving the side chosen last cycle
            travel = np.abs(offsets - e0)
            if p.turn_rate_rps > 0.0 and len(pose) > 2:
                # a side the robot faces is nearer than one it must first turn round to: it
                # heads along the side's ramp to get there (a robot turned towards one side as
                # the other became the nearer was turned round, and lost the time it had)
                d = np.arctan2(offsets - e0, ramp) - (float(pose[2]) - h[0])
                turn = np.abs(np.arctan2(np.sin(d), np.cos(d)))
                travel = travel + p.plan_speed_mps * turn / p.turn_rate_rps
            cost = np.abs(offsets) + p.travel_cost * travel + switch
            best = int(np.argmin(np.where(free, cost, np.inf)))
        elif (static >= 0.0).any():
            # no way round with the full clearance: the most room to people where the map
            # leaves room (walls do not step aside), however far (a gap in a group is the
            # least room of all: a person each side), and not a new side every cycle
            best = int(np.argmax(np.where(static >= 0.0, people - switch, -np.inf)))
        else:
            best = int(np.argmax(static - switch))
        self.offset = float(offsets[best])
        side, i = divmod(best, len(self.candidates))
        chosen, arc_chosen = sides[side][1][i], sides[side][3][i]
        # someone walking towards the robot may turn across its path: passed slowly, once the
        # robot is on its side; getting there slowly would only leave it in a group's way
        settled = abs(e0 - self.offset) <= SETTLED_M
        if squeeze and not settled:
            # no side has the full room (a walker coming down a corridor): get to the side with
            # the most before they arrive; slowing for them on the way only meets them in the
            # middle. Whoever walks the robot's way or across still sets the pace
            others = [t for t in [*tracks, *walking_on] if any(t is c for c in crossing)
                      or not _oncoming(t, x, y, along, p.moving_speed_mps)]
            self.pace = self._pace(chosen, others, x, y, along, settled, crossers=crossing,
                                   arc=arc_chosen)
        elif best >= len(self.candidates):
            # stepping steeply out of a group's way: slowing down would leave the robot in it
            # (for those walking across, as ever, the pace)
            self.pace = self._pace(chosen, crossing, x, y, along, crossers=crossing, arc=arc_chosen)
        else:
            self.pace = self._pace(chosen, [*tracks, *walking_on], x, y, along, settled,
                                   crossers=crossing, arc=arc_chosen)
        if (not settled and self.pace is not None and self.pace < max(p.paces_mps)
                and self._standing_met(x, y, near)):
            # not on its side yet, and someone walking along the path would meet the robot
            # standing where it is: waiting (or crawling) for a crosser is no refuge; it gets
            # to its side at the fastest pace (the planner's critic sees the crosser too)
            self.pace = float(max(p.paces_mps))
        full = self.offset + (e0 - self.offset) * np.clip(1.0 - s / ramp[best], 0.0, 1.0)
        out = np.array(ahead, dtype=np.float32, copy=True)
        out[:, :2] = xy + full[:, None] * normal
        d = np.diff(out[:, :2], axis=0)
        out[:-1, 2] = np.arctan2(d[:, 1], d[:, 0])
        out[-1, 2] = out[-2, 2]
        return out

    def _sides(self, slope, xy, s, normal, e0, distance, origin, resolution, corridor):
        """Every candidate offset ramped in from the robot's (``e0``) at ``slope``: the ramps'
        lengths (C), the points (C×N×2), the room each leaves to the map (less a metre where it
        leaves the ``corridor``), and how far along each its points are (C×N)."""
        ramp, pts, inside = _ramps(self.candidates, float(e0), s, float(slope), xy, normal, corridor)
        static = self._static_room(pts, distance, origin, resolution).min(axis=1)
        static = np.where(inside, static, np.minimum(static, -1.0))
        return ramp, pts, static, _arc(pts)

    def _room_to_people(self, pts, arc, near, walking_on, speed):
        """Per candidate (C×N×2, ``arc`` along it), the room it leaves to people when the robot
        drives it at ``speed``."""
        people = self._people_margin(pts, near, speed, arc=arc)
        if walking_on:   # they may walk on at any moment: now, or a second or more from now
            people = np.minimum(people, self._people_margin(pts, walking_on, speed, starts=WALK_ON_STARTS_S,
                                                            arc=arc))
        return people

    def _standing_met(self, x: float, y: float, tracks) -> bool:
        """Whether someone walking, of ``tracks``, comes within what they need (as the sides
        are judged) of the robot standing at (x, y) over the next ``refuge_horizon_s``."""
        p = self.p
        if p.refuge_horizon_s <= 0.0:
            return False
        walking = [t for t in tracks if math.hypot(t.vx, t.vy) >= p.moving_speed_mps]
        if not walking:
            return False
        n = max(int(math.ceil(p.refuge_horizon_s / REFUGE_STEP_S)), 1) + 1
        pts = np.empty((1, n, 2))
        pts[0, :, 0], pts[0, :, 1] = x, y
        rows, _ = self._walks(pts, walking, (0.0,), None)
        worst = np.full(1, np.inf)
        _room_along_walks(pts, np.linspace(0.0, p.refuge_horizon_s, n)[None], self._offsets, rows, worst)
        return bool(worst[0] < 0.0)

    def _crossing(self, tr, xy, h) -> bool:
        """Someone walking across the path (faster sideways than along it, at the path point
        nearest them): passing them on either side is no way round, waiting for them is, and
        that is the dynamic critic's to find. The lane is for people along the path."""
        if math.hypot(tr.vx, tr.vy) < self.p.moving_speed_mps:
            return False
        i = self._nearest(tr)
        c, s = math.cos(h[i]), math.sin(h[i])
        return abs(-s * tr.vx + c * tr.vy) > abs(c * tr.vx + s * tr.vy)

    def _static_room(self, pts, distance, origin, resolution) -> np.ndarray:
        """At each point (C×N×2): the room to the map minus what the body and the margin need."""
        if distance is None or origin is None:
            return np.full(pts.shape[:-1], np.inf)
        return _map_room(pts, distance, float(origin[0]), float(origin[1]), float(resolution),
                         distance.dtype.type(self.half_width + self.p.static_clearance_m))

    def _corridor(self, xy, normal, distance, origin, resolution) -> np.ndarray:
        """Per offset of the candidates' grid and path point (C×N): inside the passage the path
        runs in, reached straight sideways from it without crossing a wall (past a box on the
        path, either side). A side beyond a shelf row, reached through a gap in it, is not:
        the path critics could not pull the robot back out of there."""
        # a wall: within a step of the grid (no face falls between two offsets) for WALL_M on
        # end along the path; someone standing, or a stray return, is no wall
        need = self.half_width + self.p.static_clearance_m - self.p.step_m
        wall = self._static_room(xy[None] + self.candidates[:, None, None] * normal[None],
                                 distance, origin, resolution) + need < 0.0
        spacing = float(np.hypot(*(xy[1] - xy[0]))) if len(xy) > 1 else 1.0
        run = max(int(round(WALL_M / max(spacing, 1e-6))), 1)
        return _passage(wall, run if run < wall.shape[1] else 1, len(self.candidates) // 2)

    def _pace(self, pts, tracks, x, y, along: np.ndarray, turns: bool = True,
              crossers=(), arc=None) -> float | None:
        """The top speed for this cycle: the fastest of the paces at which the chosen path
        meets nobody (crossers included) when the robot would be at each point; the slowest if
        none does. None (no cap) without anyone near. (Leaving people along the path out of it,
        as the side is theirs, was tried on the dev split: more contacts in groups.)"""
        p = self.p
        near = [t for t in tracks if math.hypot(t.x - x, t.y - y) <= p.lookahead_m + NEAR_EXTRA_M
                and not _catching_up(t, x, y, along)]
        if not near or not p.paces_mps:
            return None
        arc = _arc(pts[None]) if arc is None else arc[None]
        walks = self._walks(pts[None], near, (0.0,), along if turns else None)   # at every pace
        for pace in sorted(p.paces_mps, reverse=True):
            if self._people_margin(pts[None], near, speed=pace, arc=arc, walks=walks)[0] >= 0.0:
                return float(pace)
        slowest = float(min(p.paces_mps))
        if p.wait_for_crossers:
            # someone walking across meets the robot even at the slowest pace: wait for them
            # to pass (a crossing group is a wall walking sideways; creeping on walks into it)
            crossers = [t for t in near if any(t is c for c in crossers)]
            if crossers and self._people_margin(pts[None], crossers, speed=slowest, arc=arc)[0] < 0.0:
                return 0.0
        return slowest

    def _people_margin(self, pts, tracks, speed: float | None = None,
                       starts=(0.0,), along=None, arc=None, walks=None) -> np.ndarray:
        """Per candidate (C×N×2, ``arc`` along it, made here if not given): the least room to
        any person when the robot passes each point, driving along it at ``speed`` (default
        plan_speed_mps); each person walks from now, or standing until each of ``starts`` (s)
        and walking from then. With ``along`` (the path's direction), someone walking towards
        the robot may also turn towards the path by each of ``turn_deg``, now or at each of
        ``turn_starts_s``. ``walks``: :meth:`_walks` of the same, made once for several
        speeds."""
        p = self.p
        arc = _arc(pts) if arc is None else arc
        times = arc / float(speed or p.plan_speed_mps)           # C×N, ± the offsets
        rows, followed = self._walks(pts, tracks, starts, along) if walks is None else walks
        paths, path_need = [], []
        for tr, need in followed:
            for walk in self._follow(tr, times):
                paths.append(walk)
                path_need.append(need)
        worst = np.full(len(pts), np.inf)
        if rows is not None:
            _room_along_walks(pts, times, self._offsets, rows, worst)
        if paths:
            _room_along_paths(pts, np.array([w[0] for w in paths]), np.array([w[1] for w in paths]),
                              np.array(path_need), worst)
        return worst

    def _walks(self, pts, tracks, starts, along) -> tuple[np.ndarray | None, list]:
        """What :meth:`_people_margin` walks everyone along whatever the robot's speed: the
        rows of :func:`_room_along_walks` (None for none), and those walking, with what they
        need, to be followed round the path's bends at the speed's times."""
        p = self.p
        rows, followed = [], []
        for tr in tracks:
            moving = math.hypot(tr.vx, tr.vy) >= p.moving_speed_mps
            vx, vy = (tr.vx, tr.vy) if moving else (0.0, 0.0)
            need = tr.radius + self.half_width + (p.moving_clearance_m if moving else p.standing_clearance_m)
            rows += [(tr.x, tr.y, 0.0, 0.0, vx, vy, start, need) for start in starts]
            if along is not None and moving:
                rows += [(tr.x, tr.y, vx, vy, tx, ty, start, need)
                         for tx, ty in self._turns(tr, pts[0, 0], along) for start in p.turn_starts_s]
            if moving and tuple(starts) == (0.0,):
                followed.append((tr, need))
        return (np.array(rows, dtype=np.float64) if rows else None), followed

    def _follow(self, tr, times) -> list[tuple[np.ndarray, np.ndarray]]:
        """Someone walking down the path towards the robot (within ``follow_deg`` of head on,
        ``follow_lateral_m`` of it) walks round its bends, as people walk a corridor: where
        they are at each of ``times`` (C×N) give or take the offsets (C×N×J), keeping their
        offset from it. None for anyone else: a constant velocity says that one coming round a
        corner walks on into the wall."""
        if self._route is None:
            return []
        xy, s, normal, tangent = self._route
        key = id(tr)
        if key not in self._followed:    # where they are on the path: the same all cycle
            self._followed[key] = self._on_path(tr)
        if self._followed[key] is None:
            return []
        start, lateral, speed = self._followed[key]
        return [_walk_round(s, xy, normal, float(tangent[0, 0]), float(tangent[0, 1]), start, lateral,
                            speed, np.ascontiguousarray(times, dtype=np.float64), self._offsets)]

    def _find_nearest(self, tracks) -> None:
        """:meth:`_nearest` for all of ``tracks`` at once, in one array operation."""
        if not tracks:
            return
        xy = self._route[0]
        tx = np.array([t.x for t in tracks], dtype=np.float64)[:, None]
        ty = np.array([t.y for t in tracks], dtype=np.float64)[:, None]
        nearest = np.argmin(np.hypot(xy[None, :, 0] - tx, xy[None, :, 1] - ty), axis=1)
        self._nearest_i.update((id(t), int(i)) for t, i in zip(tracks, nearest))

    def _nearest(self, tr) -> int:
        """The index of this cycle's path point nearest ``tr`` (the side and the follow rule
        both ask)."""
        if id(tr) not in self._nearest_i:   # shift finds them for everyone near at once
            self._find_nearest([tr])
        return self._nearest_i[id(tr)]

    def _on_path(self, tr) -> tuple[float, float, float] | None:
        """For :meth:`_follow`: how far along the path someone walking down it is, how far
        to its side, and how fast; None for anyone else."""
        xy, s, normal, tangent = self._route
        i = self._nearest(tr)
        rel = np.array([tr.x, tr.y]) - xy[i]
        lateral = float(rel @ normal[i])
        speed = math.hypot(tr.vx, tr.vy)
        towards = -(tr.vx * tangent[i, 0] + tr.vy * tangent[i, 1])
        if s[i] <= 0.0 or abs(lateral) > self.p.follow_lateral_m \
                or towards < speed * math.cos(math.radians(self.p.follow_deg)):
            return None
        return s[i] + float(rel @ tangent[i]), lateral, speed

    def _turns(self, tr, origin, along) -> list[tuple[float, float]]:
        """The velocities of someone ahead walking towards the robot (within 45° of head-on)
        turned towards the path by each of ``turn_deg``; none for anyone else."""
        ax, ay = float(along[0]), float(along[1])
        rx, ry = tr.x - float(origin[0]), tr.y - float(origin[1])
        speed = math.hypot(tr.vx, tr.vy)
        if rx * ax + ry * ay <= 0.0 or tr.vx * ax + tr.vy * ay > -speed * math.cos(math.pi / 4):
            return []
        lateral = -ay * rx + ax * ry          # > 0: left of the path; walking towards the robot,
        sign = 1.0 if lateral > 0.0 else -1.0   # they turn to it by turning left, and the reverse
        out = []
        for deg in self.p.turn_deg:
            a = sign * math.radians(deg)
            c, s = math.cos(a), math.sin(a)
            out.append((c * tr.vx - s * tr.vy, s * tr.vx + c * tr.vy))
        return out
