"""Simulated time as integer nanoseconds, and its conversion to ROS stamps.

All of ssm-sim counts time in integer nanoseconds (``int``) and steps in integer counts;
floats appear only where a physical formula needs seconds.
"""
from __future__ import annotations

from builtin_interfaces.msg import Time

NS_PER_S = 1_000_000_000


def to_msg(t_ns: int, msg: Time | None = None) -> Time:
    """Fill (or make) a ``builtin_interfaces/Time`` from integer nanoseconds ``t_ns`` [ns]."""
    if t_ns < 0:
        raise ValueError(f'negative time {t_ns} ns cannot be a ROS stamp')
    out = msg if msg is not None else Time()
    out.sec, out.nanosec = divmod(int(t_ns), NS_PER_S)
    return out


def from_msg(stamp: Time) -> int:
    """Integer nanoseconds [ns] of a ``builtin_interfaces/Time``."""
    return stamp.sec * NS_PER_S + stamp.nanosec
