"""The MPPI optimizer: sample, roll out, score, weight, update, smooth, shift.

One cycle (§2.1 of the paper, with Nav2's practical parts):
1. noise δu ~ N(0, Σ), K×T×2, drawn a cycle ahead (noise.py);
2. roll out v = u + δu through the differential-drive model with velocity and acceleration
   limits (motion_model.py);
3. every enabled critic adds its cost S(τ_k) (critics/);
4. the control cost γ/σ² · Σ_t u_t·δu_t per axis (Nav2);
5. weights w_k = exp(−(S_k − min S)/λ) / Σ_j exp(−(S_j − min S)/λ);
6. the paper's update u*_t = u_t + Σ_k w_k δu_k,t (with the raw noise: a sample clipped at the
   speed limit still pulls the sequence towards it, so the robot does reach v_max);
7. a Savitzky-Golay filter over the sequence, seeded with the last commands sent (scipy);
8. the first control is the command; the sequence shifts one step (warm start).
When every sample runs into the costmap the cycle stops: a zero command, the reason, and a fresh
sequence. When every sample meets a person it does not: it evades as well as it can.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.signal import savgol_coeffs

from dompi.planning import Status

from ..params import PlannerParams
from .critic_data import CriticData
from .scene import Scene
from .critics import CRITICS
from .motion_model import rollout, rollout_serial
from .noise import NoiseGenerator
from .update import control_cost, weighted_noise
from .update import weights as _weights

SG_WINDOW = 9   # Nav2's Savitzky-Golay window: 9 points, quadratic
SG_HISTORY = 4  # commands already sent that seed the filter
SG_COEFFS = savgol_coeffs(SG_WINDOW, 2)


def mppi_weights(costs: np.ndarray, temperature: float) -> np.ndarray:
    """w_k = exp(−(S_k − min S)/λ), normalised: the information-theoretic weights."""
    return _weights(np.asarray(costs, dtype=np.float64), float(temperature))


@dataclass
class CycleResult:
    v: float
    w: float
    status: str
    optimal: np.ndarray            # T×3 rollout of the new nominal sequence
    samples: np.ndarray            # a few sampled rollouts, S×T×3
    sample_costs: np.ndarray
    critic_ms: dict = field(default_factory=dict)
    timing_ms: dict = field(default_factory=dict)
    predictions: np.ndarray | None = None  # M×T×2 obstacle centres the dynamic critic assumed


class _Stopwatch:
    """Durations in ms by name: ``time`` runs a stage and keeps how long it took."""

    def __init__(self):
        self.ms: dict[str, float] = {}
        self._ends: dict[str, float] = {}

    def time(self, name: str, fn, *args):
        t0 = time.perf_counter()
        out = fn(*args)
        self._ends[name] = t1 = time.perf_counter()
        self.ms[name] = (t1 - t0) * 1e3
        return out

    def record(self, name: str, since: str) -> None:
        """A stage run in pieces: from the end of ``since`` until now."""
        self._ends[name] = t1 = time.perf_counter()
        self.ms[name] = (t1 - self._ends[since]) * 1e3


class Optimizer:
    def __init__(self, params: PlannerParams, dynamic: bool):
        self.params = params
        o = params.optimizer
        self.o = o
        self.lim = lim = params.limits
        # planner.critics chooses and orders them; a critic that needs tracks only with them
        critics = [CRITICS[name](getattr(params, name), params) for name in params.critics
                   if dynamic or not CRITICS[name].dynamic]
        self.critics = [c for c in critics if c.enabled]
        K, T = o.samples, o.steps
        self.controls = np.zeros((K, T, 2), dtype=np.float32)
        self.trajectories = np.zeros((K, T, 3), dtype=np.float32)
        self.headings = np.zeros((K, T, 2), dtype=np.float32)
        self.noise: NoiseGenerator | None = None
        self.v_max = self.lim.v_max_mps   # this cycle's top speed
        self.v_min = self.lim.v_min_mps   # and its fastest backing (faster while evading)
        self._evading = False             # the last cycle found every sample meeting someone
        self.escapes = self._escapes() if o.escape_samples else None
        self.reset(np.random.default_rng(0))

    def reset(self, rng: np.random.Generator, background_noise: bool = True) -> None:
        o = self.o
        self.nominal = np.zeros((o.steps, 2), dtype=np.float32)
        self.history = np.zeros((SG_HISTORY, 2), dtype=np.float32)
        self._evading = False
        if self.noise is not None:
            self.noise.close()
        self.noise = NoiseGenerator(o.samples, o.steps, o.v_std_mps, o.w_std_rps, rng,
                                    background=background_noise)

    def _rollout(self, state, velocity, nominal, noise, controls, trajectories, headings,
                 kernel=rollout) -> None:
        o, lim = self.o, self.lim
        kernel(state, float(velocity[0]), float(velocity[1]), nominal, noise, o.model_dt_s,
               self.v_min, self.v_max, lim.w_max_rps, lim.accel_mps2, lim.yaw_accel_rps2,
               controls, trajectories, headings)

    def _escapes(self) -> np.ndarray:
        """Control sequences put among the samples once every sample meets someone (E×T×2):
        stop; back off; side-step arcs left and right at two speeds; turn in place. Random
        perturbations of a nominal that drives on towards a person rarely contain them. (Always
        sampled, they made the robot dither between turning left and right near the goal.)"""
        lim, T = self.lim, self.o.steps
        seqs = [(0.0, 0.0), (lim.reverse_mps, 0.0)]
        for v in (0.25 * lim.v_max_mps, 0.5 * lim.v_max_mps):
            for w in (0.5 * lim.w_max_rps, lim.w_max_rps):
                seqs += [(v, w), (v, -w)]
        seqs += [(0.0, lim.w_max_rps), (0.0, -lim.w_max_rps)]
        out = np.zeros((len(seqs), T, 2), dtype=np.float32)
        half = T // 2
        for i, (v, w) in enumerate(seqs):
            out[i, :, 0] = v
            out[i, :half, 1] = w          # turn away, then straighten: a lane change
            out[i, half:, 1] = -w if v > 0 else w
        return out

    def cycle(self, scene: Scene, keep_samples: int = 8) -> CycleResult:
        """One cycle over ``scene``: the stages in order, each timed here, outside the
        algorithm (``timing_ms`` per stage, ``critic_ms`` per critic)."""
        clock = _Stopwatch()
        eps = clock.time("noise", self._sample, scene)
        clock.time("rollout", self._roll_out, scene, eps)
        data = self._critic_data(scene)
        critic_ms = _Stopwatch()
        for critic in self.critics:
            critic_ms.time(critic.name, critic.score, data)
        clock.record("critics", since="rollout")
        result = clock.time("update", self._update, scene, eps, data, keep_samples)
        result.critic_ms = critic_ms.ms
        result.timing_ms = clock.ms
        return result

    def _sample(self, scene: Scene) -> np.ndarray:
        """This cycle's limits and noise; once every sample met someone, the escapes among them
        and backing off as fast as ``evading_v_min_mps`` (only then: near a goal, fast backing
        made the robot overshoot and crawl back)."""
        o = self.o
        lim = self.lim.v_max_mps
        self.v_max = lim if scene.v_cap is None else min(max(scene.v_cap, 0.0), lim)
        self.v_min = self.lim.reverse_mps if self._evading else self.lim.v_min_mps
        eps = self.noise.take()
        if o.escape_samples and len(scene.obstacles) and self._evading:
            esc = self.escapes
            eps[-len(esc):] = esc - self.nominal[None]    # nominal + ε is the escape itself
        return eps

    def _roll_out(self, scene: Scene, eps: np.ndarray) -> None:
        self._rollout(scene.state, scene.velocity, self.nominal, eps, self.controls,
                      self.trajectories, self.headings)

    def _critic_data(self, scene: Scene) -> CriticData:
        o = self.o
        return CriticData(**{f.name: getattr(scene, f.name) for f in dataclasses.fields(Scene)},
                          trajectories=self.trajectories, headings=self.headings,
                          controls=self.controls, dt=o.model_dt_s,
                          costs=np.zeros(o.samples, dtype=np.float64), collision_cost=o.collision_cost)

    def _update(self, scene: Scene, eps: np.ndarray, data: CriticData, keep_samples: int) -> CycleResult:
        """Control cost, weights, the update, smoothing, the command and the warm start."""
        o = self.o
        costs = data.costs
        # Every sample meeting a person is no reason to stop in their way: the weights still
        # prefer the samples that meet them least and latest, which is the evasive manoeuvre.
        # (Judged before the control cost, which may be negative.)
        evading = bool(costs.min() >= o.collision_cost)
        if o.gamma > 0:
            control_cost(costs, self.nominal, eps, o.gamma, 1.0 / o.v_std_mps**2, 1.0 / o.w_std_rps**2)
        keep = min(keep_samples, len(costs))
        best = np.argpartition(costs, keep - 1)[:keep] if keep < len(costs) else np.arange(keep)
        best = best[np.argsort(costs[best])]
        if data.fail_flag:  # every sample runs into the costmap: stop, as Nav2 does
            self.noise.prefetch()
            self.nominal[:] = 0.0
            self.history[:] = 0.0
            return CycleResult(0.0, 0.0, Status.ALL_SAMPLES_COLLIDE.value, np.zeros((o.steps, 3), np.float32),
                               self.trajectories[best].copy(), costs[best].astype(np.float32))
        nominal = self.nominal + weighted_noise(mppi_weights(costs, o.temperature), eps)
        nominal = self._smooth(nominal)
        nominal[:, 0] = np.clip(nominal[:, 0], self.v_min, self.v_max)
        nominal[:, 1] = np.clip(nominal[:, 1], -self.lim.w_max_rps, self.lim.w_max_rps)
        v, w = float(nominal[0, 0]), float(nominal[0, 1])
        status = (Status.EVADING if evading else Status.OK).value
        self._evading = evading   # escapes and fast backing join the samples from the next cycle
        optimal = self._optimal_rollout(scene.state, scene.velocity, nominal)
        samples = self.trajectories[best].copy()
        self.history = np.vstack([self.history[1:], nominal[:1]])
        self.nominal = np.vstack([nominal[1:], nominal[-1:]])  # warm start for the next cycle
        self.noise.prefetch()
        return CycleResult(v, w, status, optimal, samples, costs[best].astype(np.float32))

    def _smooth(self, nominal: np.ndarray) -> np.ndarray:
        """The 9-point quadratic Savitzky-Golay filter over [sent history, sequence, last value
        repeated]; scipy's coefficients are Nav2's [−21, 14, 39, 54, 59, 54, 39, 14, −21]/231."""
        half = SG_WINDOW // 2
        seq = np.vstack([self.history, nominal, np.repeat(nominal[-1:], half, axis=0)])
        out = np.empty_like(nominal, dtype=np.float32)
        for j in range(2):
            out[:, j] = np.convolve(seq[:, j], SG_COEFFS, mode="valid")[: len(nominal)]
        return out

    def _optimal_rollout(self, state, velocity, nominal) -> np.ndarray:
        controls = np.zeros((1, self.o.steps, 2), dtype=np.float32)
        traj = np.zeros((1, self.o.steps, 3), dtype=np.float32)
        headings = np.zeros((1, self.o.steps, 2), dtype=np.float32)
        self._rollout(state, velocity, nominal, np.zeros((1, self.o.steps, 2), np.float32),
                      controls, traj, headings, kernel=rollout_serial)
        return traj[0]
