"""Planar pose conversions used on both sides of a message (ROS-free).

Nodes that read ``nav_msgs/Odometry`` and the headless loop (which has no messages) must
turn a quaternion back into a heading, and a body twist into course-frame velocities, with
*the same floating-point operations*, so that a headless run and a ROS run agree bit for bit.
"""
from __future__ import annotations

import math


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Heading [rad] in (-pi, pi] of a rotation quaternion (the yaw part of it)."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def body_to_course(theta: float, v_forward: float, v_left: float) -> tuple[float, float]:
    """Course-frame velocity (vx, vy) [m/s] of a body-frame one at heading ``theta`` [rad]."""
    c, s = math.cos(theta), math.sin(theta)
    return c * v_forward - s * v_left, s * v_forward + c * v_left
