"""The free-space memory's evidence on constructed scans: a return at a point is a hit, beams
passing beyond it are a free look, a nearer return hides it, and the angle widens with turning."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from services.tracker.free_space import FreeSpaceMemory
from services.tracker.params import StaticEvidenceParams

N = 360                                  # one beam a degree
INC = 2 * math.pi / N


def memory(*scans) -> FreeSpaceMemory:
    """A memory of scans, each (ranges, pose, turn rate), a tenth of a second apart."""
    m = FreeSpaceMemory(StaticEvidenceParams())
    for i, (ranges, pose) in enumerate(scans):
        m.add(SimpleNamespace(stamp=0.1 * i, ranges=np.asarray(ranges, float), angle_min=-math.pi,
                              angle_increment=INC), np.asarray(pose, float))
    return m


def ring(far: float = 5.0, **beams) -> np.ndarray:
    """Every beam returning at ``far``, and the beams named by bearing in degrees (``b0``,
    ``b90``, ``b_5`` for −5) returning where given."""
    r = np.full(N, far)
    for name, value in beams.items():
        deg = -int(name[2:]) if name.startswith("b_") else int(name[1:])
        r[(deg + 180) % N] = value
    return r


def test_a_return_at_the_point_is_a_hit_beams_beyond_it_a_free_look_a_nearer_return_hides_it():
    m = memory((ring(b0=2.0), (0.0, 0.0, 0.0)))
    assert m.evidence(np.array([[2.0, 0.0]])) == (1, 0)       # on the return
    assert m.evidence(np.array([[1.0, 0.0]])) == (0, 1)       # in front of it: seen through
    assert m.evidence(np.array([[3.0, 0.0]])) == (0, 0)       # behind it: hidden
    assert m.evidence(np.array([[2.0, 0.0], [1.0, 0.0], [3.0, 0.0]])) == (1, 1)


def test_a_neighbouring_beam_counts_for_a_hit_and_a_nearer_one_hides_the_point():
    m = memory((ring(b1=2.0), (0.0, 0.0, 0.0)))
    assert m.evidence(np.array([[1.95, 0.0]])) == (1, 0)      # the next beam returned at 2 m
    assert m.evidence(np.array([[1.5, 0.0]])) == (0, 1)       # ... and passed 1.5 m by
    m = memory((ring(b_1=1.0), (0.0, 0.0, 0.0)))
    assert m.evidence(np.array([[2.0, 0.0]])) == (0, 0)       # the beam before stopped short


def test_turning_widens_the_beams_that_must_pass_a_point_for_a_free_look():
    m = memory((ring(b2=1.0), (0.0, 0.0, 0.0)))
    point = np.array([[2.0, 0.0]])
    assert m.evidence(point, turn_rps=0.0) == (0, 1)          # 0.9°: the beams 1° either side
    assert m.evidence(point, turn_rps=1.0) == (0, 0)          # + 20 ms at 1 rad/s: 2° and more


def test_every_remembered_scan_is_a_look_from_where_it_was_taken_and_bearings_wrap():
    behind = (ring(b180=2.0), (0.0, 0.0, 0.0))                # the beam at ±180° returns at 2 m
    turned = (ring(b_90=2.0), (0.0, 0.0, -math.pi / 2))       # the same point, on the right
    beyond = (ring(far=8.0), (4.0, 0.0, 0.0))                 # 6 m off, every beam passing it
    hidden = (ring(), (4.0, 0.0, 0.0))                        # ... or stopping at 5 m
    point = np.array([[-2.0, 0.0]])
    assert memory(behind, turned, beyond, hidden).evidence(point) == (2, 1)
    # at 179°, beam 0 (at −180°) is its neighbour
    assert memory(behind).evidence(point + [0.0, 0.03]) == (1, 0)
    assert memory().evidence(point) == (0, 0)
