"""Which message type lives on which topic, so tools can decode a topic by its name."""

from __future__ import annotations

from ..msgs import ALL_MESSAGES, Message

TOPIC_TYPES: dict[str, type[Message]] = {cls.TOPIC: cls for cls in ALL_MESSAGES}


def type_for(topic: str) -> type[Message]:
    """The declared type of ``topic``; ``Message`` (any type, chosen by tag) for other topics."""
    return TOPIC_TYPES.get(topic, Message)
