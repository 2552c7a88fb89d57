"""Which side to pass people on: the reference path shifted sideways, clear of where they walk.

MPPI's path critics pull every rollout towards the reference path. A person walking down that
path turns the pull into a pull towards them, and a 2.5 s horizon is too short to find the way
round a group walking abreast: the robot stops in their way. So before each cycle the path ahead
(``lookahead_m``) is tried at lateral offsets, each ramping in from where the robot is now at
most ``max_slope`` m sideways per metre, and checked against the map (the costmap's distance
field) and against every track walked on at constant velocity to when the robot would be there
(± ``time_window_s``). The critics get the free offset nearest the path, with a cost on switching
sides; if none is free, the one with the most room. Without people near, the path is as given.

Like a driver's lane choice in front of Nav2's controller: the local planner still decides every
command; this only says which side of the people the path runs.
"""

from __future__ import annotations

import math

import numpy as np


class LaneShift:
    def __init__(self, params, half_width_m: float):
        self.p = params
        self.half_width = half_width_m
        self.offset = 0.0
        self.last_margin = None   # per candidate, the last cycle's room (m): for plots and tests
        o = np.arange(0.0, params.max_offset_m + 1e-9, params.step_m)
        self.candidates = np.concatenate([-o[:0:-1], o])   # symmetric, 0 included

    def reset(self) -> None:
        self.offset = 0.0

    def shift(self, ahead: np.ndarray, pose, tracks, distance, origin, resolution) -> np.ndarray:
        """The path ahead (N×3, from the point nearest the robot), shifted; same shape."""
        p = self.p
        if len(ahead) < 3:
            return ahead
        x, y = float(pose[0]), float(pose[1])
        near = [t for t in tracks if math.hypot(t.x - x, t.y - y) <= p.lookahead_m + 2.0]
        xy = ahead[:, :2].astype(np.float64)
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
        h = ahead[:, 2].astype(np.float64)
        normal = np.column_stack([-np.sin(h), np.cos(h)])
        e0 = float((np.array([x, y]) - xy[0]) @ normal[0])   # the robot's offset now
        if not near:
            self.offset = 0.0
            return ahead
        keep = s <= p.lookahead_m
        o = self.candidates[:, None]
        ramp = np.maximum(np.abs(o - e0) / p.max_slope, 0.5)
        lateral = o + (e0 - o) * np.clip(1.0 - s[None, keep] / ramp, 0.0, 1.0)       # C×N
        pts = xy[None, keep] + lateral[..., None] * normal[None, keep]                  # C×N×2
        margin = np.minimum(self._static_margin(pts, distance, origin, resolution),
                            self._people_margin(pts, s[keep], near))
        free = margin >= 0.0
        cost = np.abs(self.candidates) + p.switch_cost * np.abs(self.candidates - self.offset)
        if free.any():
            best = int(np.argmin(np.where(free, cost, np.inf)))
        else:   # nothing free: the most room, and not a new side every cycle for a little more
            best = int(np.argmax(margin - p.switch_cost * np.abs(self.candidates - self.offset)))
        self.offset = float(self.candidates[best])
        self.last_margin = margin
        full = self.offset + (e0 - self.offset) * np.clip(1.0 - s / ramp[best, 0], 0.0, 1.0)
        out = np.array(ahead, dtype=np.float32, copy=True)
        out[:, :2] = xy + full[:, None] * normal
        d = np.diff(out[:, :2], axis=0)
        out[:-1, 2] = np.arctan2(d[:, 1], d[:, 0])
        out[-1, 2] = out[-2, 2]
        return out

    def _static_margin(self, pts, distance, origin, resolution) -> np.ndarray:
        """Per candidate: the least room to the map minus what the body and the margin need."""
        if distance is None or origin is None:
            return np.full(len(pts), np.inf)
        n_r, n_c = distance.shape
        c = ((pts[..., 0] - origin[0]) / resolution).astype(np.int64)
        r = ((pts[..., 1] - origin[1]) / resolution).astype(np.int64)
        inside = (r >= 0) & (r < n_r) & (c >= 0) & (c < n_c)
        d = np.where(inside, distance[np.clip(r, 0, n_r - 1), np.clip(c, 0, n_c - 1)], np.inf)
        return d.min(axis=1) - (self.half_width + self.p.static_clearance_m)

    def _people_margin(self, pts, s, tracks) -> np.ndarray:
        """Per candidate: the least room to any person when the robot passes each point."""
        p = self.p
        t_at = s / p.plan_speed_mps                                                # N
        offsets = np.linspace(-p.time_window_s, p.time_window_s, 5)
        tau = np.maximum(t_at[:, None] + offsets[None], 0.0)                      # N×J
        worst = np.full(len(pts), np.inf)
        for tr in tracks:
            moving = math.hypot(tr.vx, tr.vy) >= p.moving_speed_mps
            vx, vy = (tr.vx, tr.vy) if moving else (0.0, 0.0)
            need = tr.radius + self.half_width + (p.moving_clearance_m if moving else p.standing_clearance_m)
            px = tr.x + vx * tau                                                    # N×J
            py = tr.y + vy * tau
            d = np.hypot(pts[..., 0, None] - px[None], pts[..., 1, None] - py[None])  # C×N×J
            worst = np.minimum(worst, d.min(axis=(1, 2)) - need)
        return worst
