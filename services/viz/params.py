"""Viz parameters: the ``viz`` section of config/params.yaml."""

from __future__ import annotations

from dataclasses import dataclass

from dompi.config import param


@dataclass(frozen=True)
class VizParams:
    scan_every: int = param(1, ge=1)          # draw every n-th scan
    plan_every: int = param(2, ge=1)          # draw every n-th local plan (20 Hz → 10 Hz)
