"""Safety layer parameters: the ``safety`` section of config/params.yaml.

Read by the base bridge (the last hop before CAN) and by the lockstep bench, so both size their
fields from the same numbers."""

from __future__ import annotations

from dataclasses import dataclass

from dompi.config import param


@dataclass(frozen=True)
class WarningField:
    """Nav2's ``slowdown``: a return this soon on the requested motion caps the speed."""

    enabled: bool = param(True)
    time_s: float = param(1.0, gt=0.0, le=10.0)        # contact within this time at the requested speed
    speed_mps: float = param(0.4, gt=0.0, le=5.0)      # ... caps |v| at this


@dataclass(frozen=True)
class TrackSource:
    """People from ``tracks``, predicted over the stopping time: a second source, never the only one."""

    enabled: bool = param(True)
    confirmed_only: bool = param(False)                # tentative tracks count, with their covariance
    padding_m: float = param(0.05, ge=0.0, le=2.0)     # added to each track's radius
    max_age_s: float = param(0.5, gt=0.0)              # older tracks are ignored
    max_speed_mps: float = param(3.0, gt=0.0)          # faster estimates are clipped to this
    sigmas: float = param(2.0, ge=0.0, le=5.0)         # a track's circle grows by this many σ of its
                                                       # position, and of its velocity times t
    max_growth_mps: float = param(1.5, ge=0.0, le=5.0)  # the velocity σ term at most (a brisk walk)
    max_position_growth_m: float = param(0.3, ge=0.0, le=2.0)
    # the margin kept to a person's circle grows with the requested speed to the full margin_m
    # at this speed: creeping, the robot may pass someone standing close (a protective field
    # sized by speed); fast, it keeps the whole margin
    margin_full_speed_mps: float = param(0.5, gt=0.0)
    # when they would walk into the robot even if it stopped now, a request that puts the
    # contact off within this horizon (moving away) passes: stopping would only wait for them
    escape_horizon_s: float = param(1.5, gt=0.0)
    # ... or one that, kept up over that horizon, keeps this much more room than standing
    escape_room_m: float = param(0.05, ge=0.0)
    # a person faster than this who would walk into the robot standing still within the escape
    # horizon is judged by this check alone, not as a wall by the present-motion stop
    walking_speed_mps: float = param(0.2, ge=0.0)


@dataclass(frozen=True)
class SafetyParams:
    enabled: bool = param(True)                  # the body is robot.footprint (dompi.config)
    brake_decel_mps2: float = param(3.0, gt=0.0, le=20.0)     # fields are sized with this; <= the
                                                              # firmware's quick-stop ramp (6 m/s²)
    brake_yaw_decel_rps2: float = param(6.0, gt=0.0, le=100.0)
    actuator_delay_s: float = param(0.10, ge=0.0, le=2.0)     # command on CAN to wheels braking
    command_period_s: float = param(0.02, gt=0.0, le=1.0)     # one command period of the path
    margin_m: float = param(0.10, ge=0.0, le=2.0)             # kept between the body and any return
    scan_timeout_s: float = param(0.3, gt=0.0, le=10.0)       # no valid scan newer ⇒ timeout action
    timeout_action: str = param("stop", choices=("stop", "creep"))
    creep_speed_mps: float = param(0.1, ge=0.0, le=1.0)       # |v| cap of the creep action
    min_valid_fraction: float = param(0.05, ge=0.0, le=1.0)   # fewer valid beams: the scan is bad
    moving_speed_mps: float = param(0.05, ge=0.0)             # measured motion below this is rest
    warning: WarningField = param(WarningField())
    tracks: TrackSource = param(TrackSource())
