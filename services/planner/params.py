"""Planner parameters: the ``planner`` section of config/params.yaml, with the paper's defaults.

Table 1 of the paper: K = 2000 samples, T = 30 steps, dt = 0.05 s, λ = 0.1, w_dyn = 10. Critic
weights from §2.3: PathAlign 3.0, PathFollow 5.0, PathAngle 4.0, PreferForward 7.0, static
obstacles 20.0, goal terms active within 1.0 m, v ∈ [−0.1, 0.8] m/s, ω ∈ [−1.0, 1.0] rad/s,
C_collision = 100000. Where the paper is silent the value is Nav2 MPPI's default (noted).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, make_dataclass

from dompi.config import ConfigError, param

from .mppi.critics import CRITICS


@dataclass(frozen=True)
class LimitsParams:
    """The kinematic limits every planner here obeys, DO-MPPI and the baselines alike (§2.3:
    v ∈ [−0.1, 0.8] m/s, ω ∈ [−1.0, 1.0] rad/s; accelerations: the chassis', see sim.robot)."""

    v_min_mps: float = param(-0.1)
    v_max_mps: float = param(0.8, gt=0.0)
    evading_v_min_mps: float = param(-0.1, le=0.0)    # backing out of someone's way: as fast as this
    w_max_rps: float = param(1.0, gt=0.0)
    accel_mps2: float = param(1.5, gt=0.0)
    yaw_accel_rps2: float = param(3.0, gt=0.0)

    @property
    def reverse_mps(self) -> float:
        """The fastest backing any cycle allows: v_min_mps, or evading_v_min_mps where lower."""
        return min(self.v_min_mps, self.evading_v_min_mps)


@dataclass(frozen=True)
class OptimizerParams:
    samples: int = param(2000, ge=1)                   # K
    steps: int = param(30, ge=2)                       # T
    model_dt_s: float = param(0.05, gt=0.0)            # Δt
    temperature: float = param(0.1, gt=0.0)            # λ
    gamma: float = param(0.005, ge=0.0)                # control cost: Nav2's γ/λ = 0.015/0.3 at λ = 0.1
    v_std_mps: float = param(0.2, gt=0.0)              # σ_v (Nav2 vx_std)
    w_std_rps: float = param(0.4, gt=0.0)              # σ_ω (Nav2 wz_std)
    collision_cost: float = param(100000.0, gt=0.0)    # C_collision
    escape_samples: bool = param(False)                # stop, back off, side-step arcs always sampled


@dataclass(frozen=True)
class ResumeParams:
    """Someone who stopped mid-walk may walk on (resume.py); off in the paper's form."""

    enabled: bool = param(False)
    memory_s: float = param(5.0, gt=0.0)              # a stop this long after walking is still a pause
    walking_speed_mps: float = param(0.4, gt=0.0)     # faster: the velocity remembered
    standing_speed_mps: float = param(0.2, gt=0.0)    # slower: standing, maybe walking on


@dataclass(frozen=True)
class FollowersParams:
    """Someone keeping the robot's pace behind it slows when it does (followers.py); off in the
    paper's form."""

    enabled: bool = param(False)
    range_m: float = param(3.0, gt=0.0)               # behind the robot, this near
    walking_speed_mps: float = param(0.2, gt=0.0)     # both walking its way at least this fast
    speed_margin_mps: float = param(0.15, ge=0.0)     # within this of the robot's speed
    slowed_mps: float = param(0.25, ge=0.0)           # having slowed this much to keep it,
    memory_s: float = param(5.0, gt=0.0)              # from the fastest walked this recently,
    hold_s: float = param(1.0, ge=0.0)                # for this long: a follower
    release_closing_mps: float = param(0.6, gt=0.0)   # closing faster than this: no longer one


@dataclass(frozen=True)
class LaneParams:
    """Which side of people the reference path runs (lane.py); off in the paper's form."""

    enabled: bool = param(False)
    lookahead_m: float = param(6.0, gt=0.0)
    max_offset_m: float = param(4.0, ge=0.0)
    step_m: float = param(0.1, gt=0.0)                # up to fine_within_m, then twice as coarse
    fine_within_m: float = param(2.0, ge=0.0)
    max_slope: float = param(1.0, gt=0.0)             # sideways metres per metre along the path
    steep_slope: float = param(3.0, ge=0.0)           # tried where no side is free at max_slope,
    steep_speed_mps: float = param(0.8, gt=0.0)       # at plan_speed_mps, then at this speed
    plan_speed_mps: float = param(0.6, gt=0.0)        # when the robot would be at each point
    paces_mps: list[float] = param([0.8, 0.6, 0.45, 0.3])  # candidate top speeds; the slowest if none is free
    time_window_s: float = param(1.0, ge=0.0)         # ± this around it
    moving_speed_mps: float = param(0.2, ge=0.0)      # slower tracks are people standing
    moving_clearance_m: float = param(0.5, ge=0.0)    # body edge to a walking person's edge
    standing_clearance_m: float = param(0.15, ge=0.0)
    static_clearance_m: float = param(0.10, ge=0.0)
    travel_cost: float = param(0.5, ge=0.0)           # per metre the robot must move sideways
    switch_cost: float = param(0.3, ge=0.0)           # per metre the chosen offset moves
    turn_rate_rps: float = param(0.0, ge=0.0)         # a side's travel counts the turn to face its
                                                      # ramp at this rate, as plan_speed_mps × that
                                                      # time (0: the robot's heading is not counted)
    turn_deg: list[float] = param([45.0, 90.0])       # someone walking towards the robot may turn so
    turn_starts_s: list[float] = param([0.0, 1.0, 2.0, 3.0])   # far towards the path, then
    follow_deg: float = param(30.0, ge=0.0, le=90.0)  # walking this near head-on down the path,
    follow_lateral_m: float = param(1.0, ge=0.0)      # this near it: they may follow its bends
    wait_for_crossers: bool = param(False)            # a crosser met at the slowest pace: pace 0
    refuge_horizon_s: float = param(4.0, ge=0.0)      # not on its side, and standing would be met by
                                                      # someone walking within this: the fastest pace (0: never)

    def __post_init__(self):
        bad = [v for v in self.paces_mps if not (math.isfinite(v) and v > 0.0)]
        if bad:
            raise ConfigError(f"planner.lane.paces_mps: every pace must be a finite speed > 0 (got {bad[0]!r})")
        for key, values, ok in (("turn_deg", self.turn_deg, lambda v: 0.0 < v <= 180.0),
                                ("turn_starts_s", self.turn_starts_s, lambda v: v >= 0.0)):
            bad = [v for v in values if not (math.isfinite(v) and ok(v))]
            if bad:
                raise ConfigError(f"planner.lane.{key}: {bad[0]!r} is out of range")


@dataclass(frozen=True)
class CostmapParams:
    size_m: float = param(8.0, gt=0.0)                 # rolling window side
    resolution_m: float = param(0.05, gt=0.0)
    use_static_map: bool = param(True)
    inf_is_valid: bool = param(True)                  # a no-return beam clears its length
    raytrace_range_m: float = param(5.0, gt=0.0)
    clear_moving_tracks: bool = param(True)            # keep moving people out of the costmap
    moving_speed_mps: float = param(0.2, ge=0.0)       # a track faster than this is "moving"
    track_clear_margin_m: float = param(0.15, ge=0.0)


@dataclass(frozen=True)
class PathParams:
    window_points: int = param(100, ge=2)              # path points handed to the critics
    spacing_m: float = param(0.05, gt=0.0)


@dataclass(frozen=True)
class ReplanParams:
    """The reference path planned again on the local costmap when it runs into structure."""

    enabled: bool = param(True)
    lookahead_m: float = param(3.0, gt=0.0)           # how far ahead the path is checked
    min_interval_s: float = param(1.0, ge=0.0)        # at most one search per this
    target_margin_m: float = param(0.1, ge=0.0)       # the rejoin point clears by this more
    target_past_m: float = param(1.0, ge=0.0)         # and lies this far past the blockage
    stall_s: float = param(10.0, gt=0.0)              # no progress this long: "blocked"
    progress_m: float = param(0.3, gt=0.0)            # what counts as progress
    given_paths: bool = param(False)                  # also a path the caller gave (the bench's route)
    memory_s: float = param(15.0, ge=0.0)             # structure out of sight is kept this long (0: off)
    memory_min_marked_s: float = param(1.0, ge=0.0)   # once marked this long on end (people pass)
    person_margin_m: float = param(0.3, ge=0.0)       # around a tracked person: not structure


@dataclass(frozen=True)
class DWAParams:
    """The DWA baseline (services/planner/baselines/dwa.py); tuned on `static`, then frozen."""

    window_s: float = param(0.25, gt=0.0)             # how far ahead the window reaches
    v_samples: int = param(11, ge=2)
    w_samples: int = param(21, ge=2)
    sim_time_s: float = param(1.5, gt=0.0)            # the MPPI horizon, for a fair comparison
    sim_dt_s: float = param(0.1, gt=0.0)
    lookahead_m: float = param(1.5, gt=0.0)
    obstacle_range_m: float = param(3.0, gt=0.0)      # scan returns farther than this are ignored
    safety_margin_m: float = param(0.05, ge=0.0)
    obstacle_weight: float = param(0.5, ge=0.0)
    path_weight: float = param(2.0, ge=0.0)
    goal_weight: float = param(3.0, ge=0.0)
    heading_weight: float = param(0.8, ge=0.0)
    speed_weight: float = param(1.0, ge=0.0)


@dataclass(frozen=True)
class MPCParams:
    """The MPC baseline (services/planner/baselines/mpc.py); tuned on `static`, then frozen."""

    steps: int = param(15, ge=2)                      # N: with dt_s, the same 1.5 s as DO-MPPI
    dt_s: float = param(0.1, gt=0.0)
    solve_every_s: float = param(0.1, gt=0.0)
    track_weight: float = param(1.0, ge=0.0)
    heading_weight: float = param(0.5, ge=0.0)
    du_weight: float = param(0.5, ge=0.0)
    slack_weight: float = param(1000.0, ge=0.0)
    margin_m: float = param(0.05, ge=0.0)
    obstacle_slots: int = param(12, ge=1)
    obstacle_range_m: float = param(3.0, gt=0.0)
    return_spacing_m: float = param(0.25, gt=0.0)
    max_iterations: int = param(60, ge=1)
    max_failures: int = param(5, ge=0)


@dataclass(frozen=True)
class ServiceParams:
    """The planner service's loop and its input timeouts."""

    variant: str = param("do_mppi_yield")            # do_mppi, mppi or a name in variants.py
    rate_hz: float = param(20.0, gt=0.0)
    slow_cycle_ms: float = param(50.0, gt=0.0)        # logged with its stages and counted
    plan_on_perception: bool = param(True)            # also plan the moment fresh tracks (or a scan) arrive
    numba_threads: int = param(1, ge=0)               # threads per parallel kernel (0: every core)
    odom_timeout_s: float = param(0.2, gt=0.0)
    tracks_timeout_s: float = param(0.5, gt=0.0)
    scan_timeout_s: float = param(0.5, gt=0.0)
    published_samples: int = param(8, ge=0)           # sampled rollouts in local_plan
    # services whose liveliness the robot drives by (e.g. [viz], the operator's view): while one
    # is gone the command is zero and the goal kept; [] (default) carries on without anyone
    hold_without: list[str] = param([])


# The critics' parameters are declared with the critics (services/planner/mppi/critics/): one
# field per critic found there, named as the critic, so `planner.<name>` in params.yaml sets it.
_CRITIC_ORDER = ("constraint", "goal", "goal_angle", "path_align", "path_follow", "path_angle",
                 "prefer_forward", "obstacles", "dynamic_obstacles")   # the paper's, and Nav2's


def _check_critics(self) -> None:
    from .variants import NAMES            # the variants are listed there, once

    if self.service.variant not in NAMES:
        raise ConfigError(f"planner.service.variant must be one of {list(NAMES)} "
                          f"(got {self.service.variant!r})")
    unknown = [n for n in self.critics if n not in CRITICS]
    if unknown:
        raise ConfigError(f"planner.critics: {unknown[0]!r} is not a critic "
                          f"(known: {', '.join(sorted(CRITICS))})")
    if len(set(self.critics)) != len(self.critics):
        raise ConfigError(f"planner.critics: a critic is listed twice ({self.critics})")


PlannerParams = make_dataclass("PlannerParams", [
    ("limits", LimitsParams, param(LimitsParams())),
    ("optimizer", OptimizerParams, param(OptimizerParams())),
    ("critics", list[str], param(list(_CRITIC_ORDER))),   # which critics score, in this order
    *((name, cls.Params, param(cls.Params())) for name, cls in CRITICS.items()),
    ("costmap", CostmapParams, param(CostmapParams())),
    ("path", PathParams, param(PathParams())),
    ("replan", ReplanParams, param(ReplanParams())),
    ("lane", LaneParams, param(LaneParams())),
    ("resume", ResumeParams, param(ResumeParams())),
    ("followers", FollowersParams, param(FollowersParams())),
    ("service", ServiceParams, param(ServiceParams())),
    ("dwa", DWAParams, param(DWAParams())),
    ("mpc", MPCParams, param(MPCParams())),
], frozen=True, namespace={"__post_init__": _check_critics, "__module__": __name__,
                           "__doc__": "The ``planner`` section: the optimizer, each critic's "
                                      "parameters (declared by the critic), the rest of the planner."})


def load_params() -> PlannerParams:
    from dompi.config import load

    return load().section("planner", PlannerParams)
