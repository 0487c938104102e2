"""The rclpy message class of a type name as bags and the topic table spell it."""
from __future__ import annotations

import importlib


def message_class(msgtype: str) -> type:
    """The rclpy message class of ``pkg/msg/Type`` (e.g. ``sensor_msgs/msg/Image``).

    Raises:
        ValueError: not of the form ``pkg/msg/Type``. ImportError / AttributeError: no such
            package or type installed.
    """
    parts = msgtype.split('/')
    if len(parts) != 3:
        raise ValueError(f'{msgtype!r} is not a message type of the form pkg/msg/Type')
    pkg, kind, name = parts
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)
