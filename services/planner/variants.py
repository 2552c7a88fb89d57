"""DO-MPPI with the extensions beyond the paper, by name: each is a set of overrides of the
``planner`` section. The bench measures each against the paper's form (``do_mppi``); the planner
service runs any of them (``planner.service.variant``)."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

from dompi.config import parse_section

if TYPE_CHECKING:                        # the parameters import the critics (numba): not for names
    from .params import PlannerParams

VARIANTS = {
    "do_mppi_band": {"dynamic_obstacles": {"safety_band_m": 0.8}},
    "do_mppi_cov": {"dynamic_obstacles": {"covariance_growth": True}},
    "do_mppi_plus": {"dynamic_obstacles": {"safety_band_m": 0.8, "covariance_growth": True}},
    # A 2.5 s horizon instead of 1.5 s, with fewer samples to stay inside the 2.5 ms budget.
    "do_mppi_long": {"optimizer": {"samples": 1200, "steps": 50}},
    "do_mppi_long_plus": {"optimizer": {"samples": 1200, "steps": 50},
                          "dynamic_obstacles": {"safety_band_m": 1.0, "covariance_growth": True}},
    # long_plus, and the encounters the paper does not test (issue 13): contacts cost the steps
    # left and the closing speed, growth and band scale with speed, escape manoeuvres sampled,
    # the lane and the pace (waiting for crossers), someone who stopped predicted walking on as
    # well, someone keeping pace behind not run from, and backing out of someone's way at up
    # to 0.3 m/s (Nav2 MPPI's vx_min is -0.35) instead of 0.1; elsewhere the paper's 0.1.
    "do_mppi_yield": {"optimizer": {"samples": 1200, "steps": 50, "escape_samples": True},
                      "limits": {"evading_v_min_mps": -0.3},
                      "lane": {"enabled": True, "wait_for_crossers": True},
                      "resume": {"enabled": True}, "followers": {"enabled": True},
                      "dynamic_obstacles": {"safety_band_m": 1.0, "covariance_growth": True,
                                            "collision_until_end": True,
                                            "contact_speed_steps": 20.0, "depth_steps": 10.0,
                                            "speed_scaled": True,
                                            "confirmed_only": False}},
}


# every planner the service can run: the paper's two, then the variants above
NAMES = ("do_mppi", "mppi", *VARIANTS)


def merge(base: dict, extra: dict) -> dict:
    out = dict(base)
    for key, value in extra.items():
        out[key] = merge(out.get(key) or {}, value) if isinstance(value, dict) else value
    return out


def apply(raw_planner_section: dict, name: str) -> PlannerParams:
    """The planner section with variant ``name``'s overrides (none for do_mppi and mppi)."""
    from .params import PlannerParams

    return parse_section(PlannerParams, merge(raw_planner_section or {}, VARIANTS.get(name, {})), "planner")


def with_variant(params: PlannerParams, name: str) -> PlannerParams:
    """``params`` (already parsed) with variant ``name``'s overrides."""
    raw = {f.name: dataclasses.asdict(getattr(params, f.name)) if dataclasses.is_dataclass(getattr(params, f.name))
           else getattr(params, f.name) for f in dataclasses.fields(params)}
    return apply(raw, name)
