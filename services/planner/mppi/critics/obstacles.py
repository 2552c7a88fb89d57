"""Obstacles (static safety, critical weight 20.0, the paper): costs from the local costmap.

Per trajectory point the costmap's distance field at the centre decides: beyond the circumscribed
radius plus the inflation radius nothing is owed; within the collision margin of the circumscribed
radius the exact clearance of the rectangle is read at 16 points of its outline; in between, the
centre distance minus the circumscribed radius is used (a lower bound, like Nav2's circumscribed
cost). An obstacle within the inscribed circle, which the outline could miss, is a collision.
Touching an obstacle costs C_collision once and ends that trajectory's scoring; a clearance
under the collision margin costs critical_weight × (margin − clearance)/margin per step; inside
the inflation radius, repulsion_weight × (radius − clearance) per step; both averaged over T.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from dompi.config import param

from .base import Critic

# The outline samples: corners and points along each side, in units of the half extents.


@dataclass(frozen=True)
class ObstaclesParams:
    """The costmap critic: a huge cost on touching an obstacle, a critical cost inside the
    collision margin, and a repulsion inside the inflation radius."""

    enabled: bool = param(True)
    critical_weight: float = param(20.0, ge=0.0)
    repulsion_weight: float = param(1.5, ge=0.0)       # Nav2
    collision_margin_m: float = param(0.10, ge=0.0)    # Nav2
    inflation_radius_m: float = param(0.55, ge=0.0)


_OUTLINE = np.array([[1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0],
                     [0.5, 1], [-0.5, 1], [-0.5, -1], [0.5, -1],
                     [1, 0.5], [1, -0.5], [-1, 0.5], [-1, -0.5]], dtype=np.float64)


@njit(cache=True)
def _lookup(field, x0, y0, res, x, y):
    c = int(math.floor((x - x0) / res))
    r = int(math.floor((y - y0) / res))
    if r < 0 or c < 0 or r >= field.shape[0] or c >= field.shape[1]:
        return 1e9  # outside the window: nothing known, nothing to avoid
    return field[r, c]


@njit(parallel=True, cache=True)
def _score(traj, headings, field, x0, y0, res, hl, hw, outline, margin, inflation, w_crit, w_rep,
           collision_cost, costs, collided):
    K, T = traj.shape[0], traj.shape[1]
    circ = math.hypot(hl, hw)
    reach = circ + inflation + res
    inscribed = min(hl, hw)
    for k in prange(K):
        s = 0.0
        hit = False
        for t in range(T):
            x, y = traj[k, t, 0], traj[k, t, 1]
            centre = _lookup(field, x0, y0, res, x, y)
            if centre > reach:
                continue
            if centre - 0.5 * res <= inscribed:  # an obstacle inside the body, clear of its outline
                hit = True
                break
            if centre < circ + margin + res:
                # possibly touching: the exact clearance of the rectangle, from its outline
                c, sn = headings[k, t, 0], headings[k, t, 1]
                clearance = 1e9
                for i in range(outline.shape[0]):
                    lx, ly = outline[i, 0] * hl, outline[i, 1] * hw
                    d = _lookup(field, x0, y0, res, x + c * lx - sn * ly, y + sn * lx + c * ly)
                    clearance = min(clearance, d - 0.5 * res)
            else:
                clearance = centre - 0.5 * res - circ  # a lower bound, as Nav2's circumscribed cost
            if clearance <= 0.0:
                hit = True
                break
            if clearance < margin:
                s += w_crit * (margin - clearance) / margin
            if clearance < inflation:
                s += w_rep * (inflation - clearance)
        if hit:
            costs[k] += collision_cost
            collided[k] = True
        else:
            costs[k] += s / T


class ObstaclesCritic(Critic):
    name = "obstacles"
    Params = ObstaclesParams

    def score(self, data) -> None:
        collided = np.zeros(len(data.costs), dtype=np.bool_)
        _score(data.trajectories, data.headings, data.costmap_distance, data.costmap_origin[0],
               data.costmap_origin[1], data.costmap_resolution, data.half_length, data.half_width,
               _OUTLINE, self.p.collision_margin_m, self.p.inflation_radius_m,
               self.p.critical_weight, self.p.repulsion_weight, data.collision_cost, data.costs,
               collided)
        if collided.all():
            data.fail_flag = True
