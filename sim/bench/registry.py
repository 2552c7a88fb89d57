"""Names the bench knows for planners and track sources, imported only when chosen.

Adding a planner to ``dompi bench scenarios --planner NAME`` means one line here: the module and
class of something that implements :class:`dompi.planning.Planner`.
"""

from __future__ import annotations

import importlib

import numpy as np

from dompi.errors import UserError
from dompi.msgs import Track

PLANNERS = {
    "pure_pursuit": "services.planner.baselines.pure_pursuit:PurePursuit",
    "do_mppi": "services.planner.do_mppi:DoMPPI",
    "mppi": "services.planner.do_mppi:StandardMPPI",
}


def make_planner(name: str):
    try:
        target = PLANNERS[name]
    except KeyError:
        raise UserError(f"unknown planner {name!r} (known: {', '.join(sorted(PLANNERS))})") from None
    module, cls = target.split(":")
    return getattr(importlib.import_module(module), cls)()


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


TRACK_SOURCES = {"truth": TruthTracks, "none": NoTracks}


def make_tracks(name: str):
    try:
        return TRACK_SOURCES[name]()
    except KeyError:
        raise UserError(f"unknown track source {name!r} (known: {', '.join(TRACK_SOURCES)})") from None
