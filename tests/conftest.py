"""Test isolation shared by all tiers.

Every test process gets its own DDS domain (derived from its pid) and localhost-only
discovery, so parallel or leftover runs on the same machine never see each other's
topics. Node tests use a private rclpy ``Context`` (fixture ``ros_context``).
"""
from __future__ import annotations

import os

import pytest

_DOMAIN = 120 + os.getpid() % 100  # 120..219: clear of the default 0 and of users' ids
os.environ['ROS_DOMAIN_ID'] = str(_DOMAIN)
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_LOCALHOST_ONLY', None)
os.environ.pop('ROS_STATIC_PEERS', None)


@pytest.fixture
def ros_domain() -> int:
    """The DDS domain id of this test process."""
    return _DOMAIN


@pytest.fixture
def ros_context():
    """A private, initialised rclpy Context, shut down after the test."""
    import rclpy
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        if ctx.ok():
            rclpy.shutdown(context=ctx)
