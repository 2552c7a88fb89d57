"""The real-time sim service's parameters: ``sim.service`` in config/params.yaml."""

from __future__ import annotations

from dataclasses import dataclass

from dompi.config import param


@dataclass(frozen=True)
class SimServiceParams:
    scenario: str = param("crossing_walk")      # a name in sim/scenarios/ or a YAML path
    seed: int = param(0, ge=0)                  # the batch seed and the run: the episode
    run: int = param(0, ge=0)                   # the lockstep bench draws for the same two
    step_hz: float = param(100.0, gt=0.0)       # world steps per second
    truth_hz: float = param(20.0, gt=0.0)       # sim/truth publications
    chassis: str = param("tcp:127.0.0.1:5760")  # the simulated chassis' SLCAN: tcp:HOST:PORT or pty:PATH
    lidar: str = param("tcp:127.0.0.1:5761")    # the RPLIDAR emulator: tcp:HOST:PORT or pty:PATH
    hold_until_goal: bool = param(True)         # people wait for the first goal (the stack's start-up)
    # the base bridge's odometry checkpoint, removed as a new world starts: the robot is at the
    # scenario's start, not where the last run left it ("" = none; compose's sim profile sets it)
    bridge_state_file: str = param("")
