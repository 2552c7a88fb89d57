"""Names the bench knows for planners and track sources, imported only when chosen.

Adding a planner to ``dompi bench scenarios --planner NAME`` means one line here: the module and
class of something that implements :class:`dompi.planning.Planner`.
"""

from __future__ import annotations

import importlib

import numpy as np

from dompi.errors import UserError
from dompi.msgs import Track
from services.planner.variants import VARIANTS as _VARIANT_OVERRIDES
from services.planner.variants import apply as apply_variant

PLANNERS = {
    "pure_pursuit": "services.planner.baselines.pure_pursuit:PurePursuit",
    "do_mppi": "services.planner.do_mppi:DoMPPI",
    "mppi": "services.planner.do_mppi:StandardMPPI",
    "dwa": "services.planner.baselines.dwa:DWA",
    "mpc": "services.planner.baselines.mpc:MPC",
}

# DO-MPPI with the extensions beyond the paper (services/planner/variants.py), by name.
VARIANTS = {name: ("do_mppi", overrides) for name, overrides in _VARIANT_OVERRIDES.items()}


def make_planner(name: str):
    base, overrides = VARIANTS.get(name, (name, None))
    try:
        target = PLANNERS[base]
    except KeyError:
        known = ", ".join(sorted([*PLANNERS, *VARIANTS]))
        raise UserError(f"unknown planner {name!r} (known: {known})") from None
    module, cls = target.split(":")
    planner_cls = getattr(importlib.import_module(module), cls)
    if overrides is None:
        return planner_cls()
    from dompi.config import load

    params = apply_variant(load().raw.get("planner") or {}, name)
    planner = planner_cls(params)
    planner.name = name
    return planner


class TruthTracks:
    """Ground truth in place of a tracker: every pedestrian that the current scan hits, with its
    true position and velocity. Lets planner errors be told apart from tracker errors."""

    name = "truth"

    def update(self, scan, hit_codes: np.ndarray, world) -> list[Track]:
        seen = np.unique(hit_codes[hit_codes >= 0])
        crowd = world.crowd
        return [Track(id=int(crowd.ids[i]), x=float(crowd.pos[i, 0]), y=float(crowd.pos[i, 1]),
                      vx=float(crowd.vel[i, 0]), vy=float(crowd.vel[i, 1]),
                      radius=float(crowd.radius[i]), covariance=np.zeros((4, 4)),
                      hits=1, confirmed=True) for i in seen]


class NoTracks:
    """No tracks at all: a planner sees people only in the scan."""

    name = "none"

    def update(self, scan, hit_codes, world) -> list[Track]:
        return []


class TrackerTracks:
    """The real tracker (services/tracker) on the simulated scan, with the episode's static map
    (or none, as live: ``known_map`` False)."""

    name = "tracker"

    def __init__(self, known_map: bool = True):
        self._tracker = None
        self.known_map = known_map

    def update(self, scan, hit_codes, world) -> list[Track]:
        if self._tracker is None:
            from services.tracker.tracker import Tracker

            grid = world.static.occupancy_grid(0.05) if self.known_map else None
            self._tracker = Tracker(static_map=grid)
        return self._tracker.update(scan, world.robot.pose, scan.stamp)


TRACK_SOURCES = {"truth": TruthTracks, "none": NoTracks, "tracker": TrackerTracks}


def make_tracks(name: str, known_map: bool = True):
    """A track source by name; ``known_map`` False: the tracker has no map (truth and none
    need none)."""
    try:
        source = TRACK_SOURCES[name]
    except KeyError:
        raise UserError(f"unknown track source {name!r} (known: {', '.join(TRACK_SOURCES)})") from None
    return source(known_map) if source is TrackerTracks else source()
