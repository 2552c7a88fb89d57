"""PoseHistory: interpolation inside, the ends held before, a short continuation after."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dompi.pose_history import PoseHistory


def turning(n=6, dt=0.02):
    h = PoseHistory()
    for k in range(n):
        t = k * dt
        h.add(t, (0.8 * t, 0.0, math.remainder(3.0 + 1.5 * t, math.tau)))   # crosses ±π
    return h


def test_at_and_at_many_agree_inside_and_take_the_short_way_round():
    h = turning()
    times = np.array([-0.01, 0.0, 0.013, 0.05, 0.1])
    many = h.at_many(times)
    for t, row in zip(times, many):
        one = h.at(float(t))
        assert one[:2] == pytest.approx(row[:2])
        assert math.remainder(one[2] - row[2], math.tau) == pytest.approx(0.0, abs=1e-9)
    tc = float(np.clip(0.05, 0.0, 0.1))
    assert math.remainder(many[3, 2] - (3.0 + 1.5 * tc), math.tau) == pytest.approx(0.0, abs=1e-9)
    assert many[0, 0] == pytest.approx(0.0)                          # before: the first pose


def test_after_the_newest_pose_it_goes_on_at_the_last_rate_for_a_while_only():
    h = turning()                                                     # newest at t = 0.1
    ahead = h.at(0.13)
    assert ahead[0] == pytest.approx(0.8 * 0.13)
    assert math.remainder(ahead[2] - (3.0 + 1.5 * 0.13), math.tau) == pytest.approx(0.0, abs=1e-9)
    assert h.at_many(np.array([0.13]))[0, 0] == pytest.approx(0.8 * 0.13)
    far = h.at(5.0)                                                   # capped at ahead_s
    assert far[0] == pytest.approx(0.8 * (0.1 + h.ahead_s))
    assert h.at_many(np.array([5.0]))[0, 0] == pytest.approx(far[0])


def test_one_pose_is_held_and_none_without_any():
    h = PoseHistory()
    assert h.at(1.0) is None and h.at_many(np.array([1.0])) is None
    h.add(1.0, (2.0, 3.0, 0.5))
    assert list(h.at(7.0)) == [2.0, 3.0, 0.5]
    assert h.at_many(np.array([0.0, 9.0])).tolist() == [[2.0, 3.0, 0.5]] * 2
