"""Tracker parameters: the ``tracker`` section of config/params.yaml."""

from __future__ import annotations

from dataclasses import dataclass

from dompi.config import param


@dataclass(frozen=True)
class SegmentationParams:
    gap_base_m: float = param(0.10, gt=0.0)           # breakpoint: gap > base + factor × range
    gap_range_factor: float = param(0.03, ge=0.0)     # ~4 beam spacings of an 800-beam scan
    min_points: int = param(3, ge=1)
    max_missing: int = param(1, ge=0)                 # dropped beams tolerated inside a segment
    max_range_m: float = param(10.0, gt=0.0)


@dataclass(frozen=True)
class StaticRejectionParams:
    map_margin_m: float = param(0.15, ge=0.0)         # points this close to the static map are map
    max_extent_m: float = param(1.2, gt=0.0)          # a longer segment is a wall, not a person
    line_residual_m: float = param(0.015, gt=0.0)     # straighter than this and
    line_min_length_m: float = param(0.5, gt=0.0)     # at least this long: a wall
    # longer than anyone is across, and straight within the range noise at its distance: a face
    # of a box or a wall, seen far enough away that its noise hides it from the test above
    face_min_length_m: float = param(0.7, gt=0.0)
    face_residual_per_m: float = param(0.01, ge=0.0)   # added to line_residual_m per metre of range


@dataclass(frozen=True)
class CircleParams:
    min_radius_m: float = param(0.10, gt=0.0)
    max_radius_m: float = param(0.60, gt=0.0)
    prior_radius_m: float = param(0.30, gt=0.0)       # used when the arc is too short to fit
    min_arc_points: int = param(6, ge=3)
    # the prior circle sits behind the points' line (along its normal) when their spread across
    # it is at most this share of their spread along it; more scattered: behind the nearest point
    prior_line_max_ratio: float = param(0.5, ge=0.0)


@dataclass(frozen=True)
class FilterParams:
    accel_std_mps2: float = param(1.0, gt=0.0)        # white-noise acceleration, Q
    measurement_std_m: float = param(0.04, gt=0.0)    # floor of R; the fit's residual adds to it
    occluded_std_m: float = param(0.3, ge=0.0)        # added to R when the body is partly hidden
    initial_velocity_std_mps: float = param(1.5, gt=0.0)
    gate_chi2: float = param(13.8, gt=0.0)            # 99.9 % for 2 degrees of freedom
    max_gate_m: float = param(1.2, gt=0.0)            # and never farther than this
    unfitted_std_m: float = param(0.05, ge=0.0)       # added to R when the prior radius placed it
    manoeuvre_gate_m: float = param(0.5, ge=0.0)      # a confirmed track its gate missed takes
    manoeuvre_velocity_std_mps: float = param(0.7, ge=0.0)  # one this near, its velocity freed
    manoeuvre_back_m: float = param(0.15, ge=0.0)     # but none this far back along its course
    # nobody walks faster: a detection farther from a track's last measured centre than this
    # speed over the time between, and the slack a body's centre jumps as more of it comes into
    # view, is someone else (two people seen as one track jump between them)
    max_speed_mps: float = param(2.5, gt=0.0)
    jump_slack_m: float = param(0.35, ge=0.0)


@dataclass(frozen=True)
class LifecycleParams:
    confirm_hits: int = param(3, ge=1)                # M of
    confirm_window: int = param(5, ge=1)              # N scans
    max_coast_s: float = param(1.0, ge=0.0)           # predicted only, then deleted
    # a confirmed track whose body the scan cannot see (something nearer on most of its beams)
    # coasts this long instead: in a file of walkers the one behind is hidden for seconds
    hidden_coast_s: float = param(2.0, ge=0.0)
    hidden_margin_m: float = param(0.1, ge=0.0)       # nearer than its front by this: in front of it
    moving_speed_mps: float = param(0.15, ge=0.0)     # slower is reported with zero velocity
    duplicate_distance_m: float = param(0.35, gt=0.0)  # closer detections / tracks are one body
    motion_window_s: float = param(1.0, gt=0.0)       # the measured centres that show motion
    motion_min_points: int = param(3, ge=2)           # at least this many of them
    motion_min_travel_m: float = param(0.1, ge=0.0)   # a velocity is trusted once they moved this far
    motion_travel_per_m: float = param(0.03, ge=0.0)  # or this much per metre of range, farther
    motion_min_agreement: float = param(0.7, ge=-1.0, le=1.0)  # cos(filter velocity, travel) at least
    motion_scatter_factor: float = param(2.0, ge=0.0)  # travel must beat this × the scatter
    radius_smoothing: float = param(0.2, gt=0.0, le=1.0)   # weight of a new radius in the mean
    initial_radius_var_m2: float = param(0.01, ge=0.0)  # a new track's radius variance


@dataclass(frozen=True)
class StaticEvidenceParams:
    """Free-space memory (free_space.py): static structure found without a map."""

    enabled: bool = param(True)
    window_s: float = param(4.0, gt=0.0)              # scans remembered
    min_scans: int = param(5, ge=1)                   # fewer remembered: no judgement yet
    min_span_s: float = param(1.2, ge=0.0)            # nor before they span this long
    min_observations: int = param(6, ge=1)           # point-scan looks needed to call it static
    max_free_fraction: float = param(0.35, ge=0.0, le=1.0)  # of them seen free at most
    tolerance_m: float = param(0.08, ge=0.0)          # a return this close to the point is a hit
    tolerance_fraction: float = param(0.02, ge=0.0)   # and this much of its distance more
    free_angle_deg: float = param(0.9, gt=0.0)        # seen free: every beam this near passes it too,
    timing_error_s: float = param(0.02, ge=0.0)       # and this much more per rad/s of turn rate
    max_range_m: float = param(10.0, gt=0.0)          # beyond, a beam with no return proves nothing


@dataclass(frozen=True)
class ServiceParams:
    """The service around the tracker (service.py)."""

    # a scan the odometry has not reached when the next scan comes: placed with at most this
    # much of the pose guessed ahead, else dropped
    max_extrapolation_s: float = param(0.02, ge=0.0)


@dataclass(frozen=True)
class TrackerParams:
    segmentation: SegmentationParams = param(SegmentationParams())
    static_rejection: StaticRejectionParams = param(StaticRejectionParams())
    static_evidence: StaticEvidenceParams = param(StaticEvidenceParams())
    circle: CircleParams = param(CircleParams())
    filter: FilterParams = param(FilterParams())
    lifecycle: LifecycleParams = param(LifecycleParams())
    service: ServiceParams = param(ServiceParams())
