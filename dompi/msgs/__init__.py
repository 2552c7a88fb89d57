"""dompi messages: typed dataclasses with ``encode() -> bytes`` and ``decode(bytes)`` on msgpack."""

from .codec import SCHEMA_VERSION, DecodeError, EncodeError, Message, Record, decode_any
from .messages import (
    ALL_MESSAGES,
    CAN_LINK_STATES,
    CONTROL_MODES,
    BaseState,
    CmdVel,
    Goal,
    LocalPlan,
    Odometry,
    Path,
    SAFETY_ACTIONS,
    SAFETY_LIMITING,
    Safety,
    Scan,
    SimTruth,
    Track,
    Tracks,
)

__all__ = [
    "SCHEMA_VERSION", "DecodeError", "EncodeError", "Message", "Record", "decode_any",
    "ALL_MESSAGES", "CAN_LINK_STATES", "CONTROL_MODES", "BaseState", "CmdVel", "Goal",
    "LocalPlan", "Odometry", "Path", "SAFETY_ACTIONS", "SAFETY_LIMITING", "Safety", "Scan", "SimTruth", "Track", "Tracks",
]
