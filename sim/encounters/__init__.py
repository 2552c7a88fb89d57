"""The encounter suite: families of everyday encounters with people, drawn per seed.

``family("head_on", people="blind")`` is a scenario like the files in sim/scenarios/ (it has
``episode(seed, rng)``), so the lockstep bench runs it the same way. Every family draws a layout
(hall, corridor, aisle; straight or L), then its people, from families.yaml. Seeds are split
once and for all: runs under a batch seed below EVAL_SEED are the ``dev`` split, to look at and
tune on; EVAL_SEED and above are ``eval``, which nobody tunes on and every reported number uses.
Within eval, ``eval2`` (batch seed 2·EVAL_SEED) is a second draw that is only ever measured, never
traced: a miss on ``eval`` that was looked into no longer counts as held out, and eval2 says
whether the eval numbers still hold on runs nobody has seen.
"""

from __future__ import annotations

import functools
import math
import zlib
from pathlib import Path

import numpy as np
import yaml

from dompi.errors import UserError

from ..pedestrians import PedestrianSpec
from ..scenario import Draws, Episode, densify
from ..scenario import load as load_scenario
from ..world import StaticWorld
from .families import BUILDERS, STRAIGHT, Context
from .layout import draw_layout

SPEC_FILE = Path(__file__).with_name("families.yaml")
EVAL_SEED = 1_000_000
SPLITS = {"dev": 0, "eval": EVAL_SEED, "eval2": 2 * EVAL_SEED}
PEOPLE = ("blind", "reactive")
PREFIX = "encounter:"


@functools.lru_cache(maxsize=8)
def spec(ranges: str = "") -> dict:
    """families.yaml, with a dev probe's ``ranges`` file (a path; "" for none) merged over it."""
    base = yaml.safe_load(SPEC_FILE.read_text())
    return merge_ranges(base, _read_ranges(ranges), ranges) if ranges else base


def _read_ranges(path: str) -> dict:
    try:
        raw = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise UserError(f"encounter ranges {path}: {exc}") from None
    if not isinstance(raw, dict):
        raise UserError(f"encounter ranges {path}: a mapping like families.yaml's is needed")
    return raw


def merge_ranges(base: dict, over: dict, where: str, _at: str = "") -> dict:
    """``over`` laid on ``base`` key by key: a mapping goes deeper, anything else replaces. A key
    families.yaml does not have is refused by name (a typo would leave the draw as it was)."""
    out = dict(base)
    for k, v in over.items():
        name = f"{_at}.{k}" if _at else str(k)
        if k not in base:
            raise UserError(f"encounter ranges {where}: no key {name} in families.yaml")
        if isinstance(base[k], dict) != isinstance(v, dict):
            raise UserError(f"encounter ranges {where}: {name} must be "
                            + ("a mapping" if isinstance(base[k], dict) else "a value or a list"))
        out[k] = merge_ranges(base[k], v, where, name) if isinstance(v, dict) else v
    return out


def names() -> list[str]:
    return list(spec()["families"])


def split_of(seed: int) -> str:
    return "eval" if seed >= EVAL_SEED else "dev"


class Family(Draws):
    """One family as a scenario: ``episode(seed, rng)`` draws one encounter."""

    def __init__(self, name: str, people: str = "blind", ranges: str = ""):
        if name not in spec()["families"]:
            raise UserError(f"unknown encounter family {name!r} (known: {', '.join(names())})")
        if people not in PEOPLE:
            raise UserError(f"unknown kind of people {people!r} (known: {', '.join(PEOPLE)})")
        spec(ranges)                     # a bad ranges file is refused here, before any worker
        self.family, self.people, self.ranges = name, people, ranges
        self.name = name if people == "blind" else f"{name} ({people})"
        self.description = f"encounter family {name}, {people} people" + (
            f", ranges from {ranges}" if ranges else "")
        self.source = key(name, people, ranges)

    def episode(self, seed: int, rng: np.random.Generator) -> Episode:
        # the family's own stream, so that run i of two families is not the same draw
        rng = np.random.default_rng([int(rng.integers(2**62)), zlib.crc32(self.family.encode())])
        return build(self.family, self.people, seed, rng, self.name, self.ranges)


def key(name: str, people: str = "blind", ranges: str = "") -> str:
    """The bench's name for a family: ``encounter:head_on``, ``encounter:head_on+reactive``, and
    with a dev probe's ranges file ``encounter:head_on@probes/narrow.yaml``."""
    return PREFIX + name + ("" if people == "blind" else f"+{people}") + (f"@{ranges}" if ranges else "")


def from_key(text: str) -> Family:
    text, _, ranges = text[len(PREFIX):].partition("@")
    name, _, people = text.partition("+")
    return Family(name, people or "blind", ranges)


def load(name_or_path: str):
    """What the benches and the simulator run: a scenario (a name in sim/scenarios/ or a file)
    or a family by its key (``encounter:head_on``), drawn the same way by either."""
    return from_key(name_or_path) if name_or_path.startswith(PREFIX) else load_scenario(name_or_path)


def build(family: str, people: str, seed: int, rng: np.random.Generator, label: str,
          ranges: str = "") -> Episode:
    s = spec(ranges)
    fam = s["families"][family]
    kinds = fam["layouts"]
    kind = kinds[int(rng.integers(len(kinds)))]
    lay = draw_layout(kind, s["layouts"][kind], rng, straight=family in STRAIGHT)
    timing = s["timing"]
    if family == "mixed":
        count = int(fam["count"][int(rng.integers(len(fam["count"])))])
        chosen = rng.choice(len(fam["families"]), size=count, replace=False)
        raw = []
        for i in sorted(chosen):
            sub = fam["families"][int(i)]
            raw += BUILDERS[sub](Context(lay, rng, s["families"][sub], timing))
    else:
        raw = BUILDERS[family](Context(lay, rng, fam, timing))
    specs = []
    for i, p in enumerate(raw):
        specs.append(PedestrianSpec(id=i + 1, radius_m=float(rng.uniform(*timing["radius_m"])),
                                    jitter_mps=float(rng.uniform(*timing["jitter_mps"])),
                                    reactive=people == "reactive", **p))
    boxes, bounds = lay.static(rng)
    goal = lay.at(lay.length_m)
    free_s = timing["robot_start_delay_s"] + lay.length_m / timing["robot_speed_mps"]
    timeout = 3.0 * free_s + 10.0
    slowest = min((p.speed_mps for p in specs if p.speed_mps > 0), default=math.inf)
    if family == "overtaking":     # behind a slow walker in a corridor: time to follow them out
        timeout = max(timeout, (lay.length_m + 1.0) / slowest + 15.0)
    points = np.array([[0.0, 0.0], *lay.route(), goal], dtype=np.float64)
    return Episode(name=label, seed=seed, timeout_s=timeout, start=(0.0, 0.0, 0.0),
                   goal=(float(goal[0]), float(goal[1]), None), goal_tolerance_m=0.25,
                   route=densify(points), static=StaticWorld(boxes, [], tuple(bounds)),
                   pedestrians=specs, meta={"family": family, "people": people,
                                            "layout": lay.kind, "turn": lay.turn,
                                            "width_m": round(lay.width_m, 3),
                                            "length_m": round(lay.length_m, 3),
                                            "free_path_s": free_s,
                                            **({"ranges": ranges} if ranges else {})})
