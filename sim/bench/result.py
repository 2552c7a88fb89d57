"""One lockstep episode's result, typed: what the metrics recorder measures (``metrics.py``) and
what the batch adds (which planner, run, track source). Written once, so that an error record, a
result and the JSON files cannot disagree on the schema."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Timing:
    planner_ms_mean: float = 0.0
    planner_ms_p99: float = 0.0
    wall_s: float = 0.0
    harness_fraction: float | None = None      # share of the wall time outside the planner


@dataclass
class EpisodeResult:
    scenario: str
    seed: int
    outcome: str                               # success, collision, timeout, or error
    success: bool = False
    collision: bool = False
    collided_with: str | None = None           # "pedestrian 2", "static"
    collision_kind: str | None = None          # active, passive, static (World.contact_kind)
    contact_speed_mps: float | None = None     # the robot's speed towards what it touched
    safety: dict | None = None                 # the safety layer's action shares and interventions
    frozen_s: float = 0.0                      # stopped > 2 s while a passage was open
    time_to_goal_s: float | None = None
    sim_time_s: float = 0.0
    steps: int = 0
    path_length_m: float = 0.0
    ate_m: float | None = None                 # mean distance from the route
    min_ped_gap_m: float | None = None         # body to body; None without people
    min_ped_center_m: float | None = None
    min_static_clearance_m: float | None = None
    first_sight_s: float | None = None
    response_time_s: float | None = None
    trajectory: np.ndarray | None = None       # t, x, y, theta, v, w, cmd_v, cmd_w per step
    pedestrian_tracks: np.ndarray | None = None
    timing: Timing = field(default_factory=Timing)
    planner_step_ms: np.ndarray = field(default_factory=lambda: np.zeros(0, np.float32))
    # what the batch adds
    planner: str = ""
    run: int = 0
    tracks: str = ""                           # truth, tracker, none
    safety_layer: bool = False
    known_map: bool = True                     # the building's map and route given (False: goal only)
    source: str = ""                           # the scenario's name or file, to draw it again
    meta: dict = field(default_factory=dict)   # the episode's drawn parameters (encounters)
    foresight: dict | None = None              # a contact judged: could it be avoided? (foresight.py)
    error: str | None = None
    traceback: str | None = None

    @classmethod
    def failed(cls, scenario: str, planner: str, run: int, seed: int, tracks: str, safety: bool,
               exc: BaseException, trace: str, known_map: bool = True) -> "EpisodeResult":
        """A planner that crashed is a result of the batch, not the batch's end."""
        return cls(scenario=scenario, seed=seed, outcome="error", planner=planner, run=run,
                   tracks=tracks, safety_layer=safety, known_map=known_map, source=scenario,
                   error=f"{type(exc).__name__}: {exc}", traceback=trace)

    def to_dict(self, skip: frozenset[str] = frozenset()) -> dict:
        """The fields as a mapping (JSON files, figures); arrays stay arrays."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name not in skip}
        if "timing" in out:
            out["timing"] = dataclasses.asdict(self.timing)
        return out
