"""Tracker parameters: the ``tracker`` section of config/params.yaml."""

from __future__ import annotations

from dataclasses import dataclass

from dompi.config import param


@dataclass(frozen=True)
class SegmentationParams:
    gap_base_m: float = param(0.10, gt=0.0)           # breakpoint: gap > base + factor × range
    gap_range_factor: float = param(0.03, ge=0.0)     # ~4 beam spacings of an 800-beam scan
    min_points: int = param(3, ge=1)
    max_missing: int = param(2, ge=0)                 # dropped beams tolerated inside a segment
    max_range_m: float = param(10.0, gt=0.0)


@dataclass(frozen=True)
class StaticRejectionParams:
    map_margin_m: float = param(0.15, ge=0.0)         # points this close to the static map are map
    max_extent_m: float = param(1.2, gt=0.0)          # a longer segment is a wall, not a person
    line_residual_m: float = param(0.015, gt=0.0)     # straighter than this and
    line_min_length_m: float = param(0.5, gt=0.0)     # at least this long: a wall


@dataclass(frozen=True)
class CircleParams:
    min_radius_m: float = param(0.10, gt=0.0)
    max_radius_m: float = param(0.60, gt=0.0)
    prior_radius_m: float = param(0.30, gt=0.0)       # used when the arc is too short to fit
    min_arc_points: int = param(6, ge=3)


@dataclass(frozen=True)
class FilterParams:
    accel_std_mps2: float = param(1.0, gt=0.0)        # white-noise acceleration, Q
    measurement_std_m: float = param(0.04, gt=0.0)    # floor of R; the fit's residual adds to it
    occluded_std_m: float = param(0.3, ge=0.0)        # added to R when the body is partly hidden
    initial_velocity_std_mps: float = param(1.5, gt=0.0)
    gate_chi2: float = param(13.8, gt=0.0)            # 99.9 % for 2 degrees of freedom
    max_gate_m: float = param(1.2, gt=0.0)            # and never farther than this


@dataclass(frozen=True)
class LifecycleParams:
    confirm_hits: int = param(3, ge=1)                # M of
    confirm_window: int = param(5, ge=1)              # N scans
    max_coast_s: float = param(1.0, ge=0.0)           # predicted only, then deleted
    moving_speed_mps: float = param(0.15, ge=0.0)     # slower is reported with zero velocity
    duplicate_distance_m: float = param(0.35, gt=0.0)  # closer detections / tracks are one body


@dataclass(frozen=True)
class TrackerParams:
    segmentation: SegmentationParams = param(SegmentationParams())
    static_rejection: StaticRejectionParams = param(StaticRejectionParams())
    circle: CircleParams = param(CircleParams())
    filter: FilterParams = param(FilterParams())
    lifecycle: LifecycleParams = param(LifecycleParams())
