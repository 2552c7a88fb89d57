"""The local costmap from scans, and the reference path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dompi.grid import OCCUPIED, OccupancyGrid
from dompi.msgs import Scan, Track
from services.planner.costmap import LocalCostmap
from services.planner.params import CostmapParams
from services.planner.reference_path import PathWindow, astar, straight_line

N = 360


def scan_with(hits: dict[int, float]) -> Scan:
    """A scan of N beams from -π; beams not in ``hits`` have no return."""
    r = np.full(N, np.inf, np.float32)
    for i, d in hits.items():
        r[i] = d
    return Scan(stamp=1.0, angle_min=-math.pi, angle_increment=2 * math.pi / N, ranges=r)


def beam_at(angle: float) -> int:
    return int(round((angle + math.pi) / (2 * math.pi / N))) % N


def cost_at(cm: LocalCostmap, x: float, y: float) -> float:
    c = int((x - cm.origin[0]) / cm.res)
    r = int((y - cm.origin[1]) / cm.res)
    return float(cm.distance[r, c])


def test_a_return_is_marked_where_it_hit_and_the_field_grows_from_it():
    cm = LocalCostmap()
    cm.update(scan_with({beam_at(0.0): 2.0}), (0.0, 0.0, 0.0))
    assert cost_at(cm, 2.01, 0.01) == 0.0
    assert math.isclose(cost_at(cm, 1.0, 0.01), 1.0, abs_tol=0.06)
    # the same return seen by a robot turned by 90° lies 2 m to its left
    cm = LocalCostmap()
    cm.update(scan_with({beam_at(0.0): 2.0}), (0.0, 0.0, math.pi / 2))
    assert cost_at(cm, 0.01, 2.01) == 0.0


def test_an_obstacle_that_moved_is_cleared_by_the_beams_that_now_pass():
    cm = LocalCostmap()
    cm.update(scan_with({beam_at(0.0): 1.5}), (0.0, 0.0, 0.0))
    assert cost_at(cm, 1.51, 0.01) == 0.0
    cm.update(scan_with({beam_at(0.0): 3.0}), (0.0, 0.0, 0.0))
    assert cost_at(cm, 1.51, 0.01) > 0.0, "the old return must be ray-traced away"
    assert cost_at(cm, 3.01, 0.01) == 0.0


def test_no_return_clears_only_when_inf_is_valid():
    for inf_is_valid, cleared in ((True, True), (False, False)):
        cm = LocalCostmap(CostmapParams(inf_is_valid=inf_is_valid))
        cm.update(scan_with({beam_at(0.0): 1.5}), (0.0, 0.0, 0.0))
        cm.update(scan_with({}), (0.0, 0.0, 0.0))
        assert (cost_at(cm, 1.51, 0.01) > 0.0) == cleared


def test_moving_tracks_stay_out_of_the_costmap_when_asked():
    walker = Track(id=1, x=2.0, y=0.0, vx=0.0, vy=1.0, radius=0.3, confirmed=True)
    for clear, marked in ((True, False), (False, True)):
        cm = LocalCostmap(CostmapParams(clear_moving_tracks=clear))
        cm.update(scan_with({beam_at(0.0): 1.75}), (0.0, 0.0, 0.0), [walker])
        assert (cost_at(cm, 1.76, 0.01) == 0.0) == marked


def test_marks_stay_put_in_the_world_when_the_window_rolls():
    cm = LocalCostmap(CostmapParams(inf_is_valid=False))  # no clearing: only the roll acts
    cm.update(scan_with({beam_at(math.pi / 2): 1.0}), (0.0, 0.0, 0.0))
    assert cost_at(cm, 0.01, 1.01) == 0.0
    cm.update(scan_with({}), (1.23, 0.0, 0.0))  # moved: the window shifts by whole cells
    assert cost_at(cm, 0.01, 1.01) == 0.0


@pytest.mark.parametrize("origin", [-5.0, -5.013])  # aligned with the window (a slice), and not
def test_static_map_lies_underneath(origin):
    grid = OccupancyGrid(origin, origin, 0.05, np.zeros((200, 200), np.uint8))
    grid.data[100:, 140:142] = OCCUPIED  # a wall at x ≈ 2 m for y >= 0
    cm = LocalCostmap()
    cm.update(scan_with({}), (0.0, 0.0, 0.0), static_map=grid)
    assert cost_at(cm, 2.01, 1.0) == 0.0
    assert cost_at(cm, 2.01, -1.0) > 0.5


def test_astar_goes_around_a_wall_with_clearance():
    grid = OccupancyGrid(-1.0, -3.0, 0.05, np.zeros((120, 240), np.uint8))
    grid.data[20:90, 100:104] = OCCUPIED  # a wall at x = 4 m from y = -2 to 1.5
    path = astar(grid, (0.0, 0.0, 0.0), (8.0, 0.0), clearance_m=0.35)
    assert path is not None
    assert np.allclose(path[0, :2], [0, 0]) and np.allclose(path[-1, :2], [8, 0])
    occ_y, occ_x = np.nonzero(grid.data)
    ox, oy = grid.origin_x + (occ_x + 0.5) * 0.05, grid.origin_y + (occ_y + 0.5) * 0.05
    d = np.hypot(path[:, None, 0] - ox[None], path[:, None, 1] - oy[None]).min(axis=1)
    assert d.min() >= 0.3, "the path must keep its clearance"
    assert np.all(np.hypot(*np.diff(path[:, :2], axis=0).T) <= 0.051)


def test_astar_reports_no_path_when_the_goal_is_walled_in():
    grid = OccupancyGrid(-1.0, -3.0, 0.05, np.zeros((120, 240), np.uint8))
    grid.data[:, 100:104] = OCCUPIED
    assert astar(grid, (0.0, 0.0), (8.0, 0.0), clearance_m=0.35) is None


def test_straight_line_and_window():
    path = straight_line((0.0, 0.0), (10.0, 0.0), 0.05)
    assert len(path) == 201 and np.allclose(path[:, 2], 0.0)
    w = PathWindow(path, 100)
    assert np.allclose(w.window(0.0, 0.0)[0, :2], [0, 0])
    win = w.window(3.02, 0.3)
    assert len(win) == 100 and math.isclose(win[0, 0], 3.0, abs_tol=0.03)
    assert math.isclose(w.window(0.0, 0.0)[0, 0], 3.0, abs_tol=0.03), "the window never goes back"
