"""The safety layer on the command path: protective and warning fields on the raw scan, people
from tracks as a second source, and a scan timeout. Pure (no Zenoh): the base bridge, the
lockstep bench and the tests call the same code."""

from .layer import ACTIONS, Decision, SafetyLayer
from .params import SafetyParams

__all__ = ["ACTIONS", "Decision", "SafetyLayer", "SafetyParams"]
