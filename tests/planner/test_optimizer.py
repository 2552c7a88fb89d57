"""The optimizer's arithmetic against a direct implementation of the paper's formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dompi.planning import Footprint
from services.planner.mppi.optimizer import SG_COEFFS, Optimizer, mppi_weights
from services.planner.mppi.scene import Scene
from services.planner.mppi.update import weighted_noise

from helpers import params


class FixedCosts:
    """A stand-in critic that adds given costs, so the update can be checked by hand."""

    name = "fixed"
    enabled = True

    def __init__(self, costs):
        self.costs = np.asarray(costs, dtype=np.float64)

    def score(self, data):
        data.costs += self.costs


def cycle(opt, state=(0.0, 0.0, 0.0), velocity=(0.3, 0.0), field=None):
    T = opt.o.steps
    return opt.cycle(Scene(
        state=np.array(state), velocity=np.array(velocity), path=np.zeros((0, 3), np.float32),
        goal=np.array([10.0, 0.0, np.nan]), goal_distance=10.0,
        costmap_distance=np.full((160, 160), 100.0, np.float32) if field is None else field,
        costmap_origin=(-4.0, -4.0), costmap_resolution=0.05, footprint=Footprint(),
        obstacles=np.zeros((0, T, 2), np.float32), obstacle_radii=np.zeros((0, T), np.float32)))


def test_weights_are_the_softmax_of_the_paper():
    costs = np.array([3.0, 1.0, 2.5, 1.2])
    lam = 0.7
    direct = [math.exp(-c / lam) for c in costs]
    direct = np.array(direct) / sum(direct)
    assert np.allclose(mppi_weights(costs, lam), direct, rtol=1e-12)
    # subtracting min S changes nothing but the numerics: huge costs do not overflow
    assert np.allclose(mppi_weights(costs + 1e6, lam), direct, rtol=1e-9)


def test_savitzky_golay_coefficients_are_nav2s():
    assert np.allclose(SG_COEFFS * 231, [-21, 14, 39, 54, 59, 54, 39, 14, -21])


def test_cycle_update_equals_the_paper_formula_for_small_k():
    K, T, lam, gamma = 6, 12, 0.5, 0.01
    p = params(optimizer={"samples": K, "steps": T, "temperature": lam, "gamma": gamma,
                          "v_std_mps": 0.05, "w_std_rps": 0.05})
    opt = Optimizer(p, dynamic=False)
    opt.reset(np.random.default_rng(3), background_noise=False)
    u = np.column_stack([np.full(T, 0.4), np.linspace(-0.2, 0.2, T)]).astype(np.float32)
    opt.nominal = u.copy()
    opt.history = np.tile(u[:1], (4, 1))
    state_costs = np.array([5.0, 1.0, 3.0, 2.0, 4.0, 1.5])
    opt.critics = [FixedCosts(state_costs)]
    eps = np.random.default_rng(3).standard_normal((K, T, 2), dtype=np.float32) * np.float32([0.05, 0.05])
    r = cycle(opt, velocity=(0.4, -0.2))
    # the reference, written out: S_k + γ Σ_t Σ_j u_tj ε_ktj / σ_j², softmax, u + Σ_k w_k ε_k
    S = [state_costs[k] + gamma * sum(u[t, j] * eps[k, t, j] / 0.05**2 for t in range(T) for j in range(2))
         for k in range(K)]
    e = [math.exp(-(s - min(S)) / lam) for s in S]
    w = [x / sum(e) for x in e]
    updated = u + sum(w[k] * eps[k] for k in range(K))
    padded = np.vstack([np.tile(u[:1], (4, 1)), updated, np.repeat(updated[-1:], 4, axis=0)])
    smoothed = np.array([[sum(SG_COEFFS[i] * padded[t + i, j] for i in range(9)) for j in range(2)]
                         for t in range(T)])
    assert r.status == "ok"
    assert math.isclose(r.v, smoothed[0, 0], abs_tol=1e-5)
    assert math.isclose(r.w, smoothed[0, 1], abs_tol=1e-5)
    # warm start: the sequence shifts by one step, the last control repeated
    assert np.allclose(opt.nominal[:-1], smoothed[1:], atol=1e-5)
    assert np.allclose(opt.nominal[-1], smoothed[-1], atol=1e-5)


def test_weighted_noise_matches_a_direct_sum():
    rng = np.random.default_rng(0)
    w = rng.random(7)
    w /= w.sum()
    eps = rng.standard_normal((7, 5, 2)).astype(np.float32)
    assert np.allclose(weighted_noise(w, eps), np.einsum("k,ktj->tj", w, eps), atol=1e-6)


def test_all_samples_in_collision_stop_the_robot_and_say_so():
    opt = Optimizer(params(optimizer={"samples": 64, "steps": 10}), dynamic=False)
    opt.reset(np.random.default_rng(0), background_noise=False)
    field = np.zeros((160, 160), np.float32)  # every cell lethal: the robot is inside an obstacle
    r = cycle(opt, field=field)
    assert (r.v, r.w) == (0.0, 0.0)
    assert r.status == "all samples collide"
    assert not opt.nominal.any(), "the sequence must restart from rest"


@pytest.mark.parametrize("background", [False, True])
def test_noise_stream_is_the_same_with_or_without_the_thread(background):
    def commands(bg):
        opt = Optimizer(params(optimizer={"samples": 128, "steps": 10}), dynamic=False)
        opt.reset(np.random.default_rng(42), background_noise=bg)
        return [cycle(opt).v for _ in range(3)]

    assert commands(background) == commands(False)


def test_the_robot_backs_off_fast_only_while_every_sample_meets_someone():
    K = 64
    p = params(optimizer={"samples": K, "steps": 12, "v_std_mps": 1.0},
               limits={"v_min_mps": -0.1, "evading_v_min_mps": -0.3})
    opt = Optimizer(p, dynamic=False)
    opt.reset(np.random.default_rng(5), background_noise=False)
    calm, met = FixedCosts(np.zeros(K)), FixedCosts(np.full(K, p.optimizer.collision_cost))
    slowest = []
    for critic in (calm, met, met, calm, calm):
        opt.critics = [critic]
        r = cycle(opt, velocity=(-0.1, 0.0))
        slowest.append(float(opt.controls[:, :, 0].min()))
    assert r.status == "ok"
    # the first cycle backs off at most at v_min; the one after every sample met someone (the
    # second) did not yet know; the third may back off at 0.3 m/s; calm again, 0.1 m/s
    assert slowest[0] >= -0.1 - 1e-6 and slowest[1] >= -0.1 - 1e-6
    assert slowest[2] < -0.25 and slowest[4] >= -0.1 - 1e-6
