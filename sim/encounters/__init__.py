"""The encounter suite: families of everyday encounters with people, drawn per seed.

``family("head_on", people="blind")`` is a scenario like the files in sim/scenarios/ (it has
``episode(seed, rng)``), so the lockstep bench runs it the same way. Every family draws a layout
(hall, corridor, aisle; straight or L), then its people, from families.yaml. Seeds are split
once and for all: runs under a batch seed below EVAL_SEED are the ``dev`` split, to look at and
tune on; EVAL_SEED and above are ``eval``, which nobody tunes on and every reported number uses.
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
SPLITS = {"dev": 0, "eval": EVAL_SEED}
PEOPLE = ("blind", "reactive")
PREFIX = "encounter:"


@functools.lru_cache(maxsize=1)
def spec() -> dict:
    return yaml.safe_load(SPEC_FILE.read_text())


def names() -> list[str]:
    return list(spec()["families"])


def split_of(seed: int) -> str:
    return "eval" if seed >= EVAL_SEED else "dev"


class Family(Draws):
    """One family as a scenario: ``episode(seed, rng)`` draws one encounter."""

    def __init__(self, name: str, people: str = "blind"):
        if name not in spec()["families"]:
            raise UserError(f"unknown encounter family {name!r} (known: {', '.join(names())})")
        if people not in PEOPLE:
            raise UserError(f"unknown kind of people {people!r} (known: {', '.join(PEOPLE)})")
        self.family, self.people = name, people
        self.name = name if people == "blind" else f"{name} ({people})"
        self.description = f"encounter family {name}, {people} people"
        self.source = key(name, people)

    def episode(self, seed: int, rng: np.random.Generator) -> Episode:
        # the family's own stream, so that run i of two families is not the same draw
        rng = np.random.default_rng([int(rng.integers(2**62)), zlib.crc32(self.family.encode())])
        return build(self.family, self.people, seed, rng, self.name)


def key(name: str, people: str = "blind") -> str:
    """The bench's name for a family: ``encounter:head_on`` or ``encounter:head_on+reactive``."""
    return PREFIX + name + ("" if people == "blind" else f"+{people}")


def from_key(text: str) -> Family:
    name, _, people = text[len(PREFIX):].partition("+")
    return Family(name, people or "blind")


def load(name_or_path: str):
    """What the benches and the simulator run: a scenario (a name in sim/scenarios/ or a file)
    or a family by its key (``encounter:head_on``), drawn the same way by either."""
    return from_key(name_or_path) if name_or_path.startswith(PREFIX) else load_scenario(name_or_path)


def build(family: str, people: str, seed: int, rng: np.random.Generator, label: str) -> Episode:
    s = spec()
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
                                            "free_path_s": free_s})
