"""Helpers of the in-process fault tests (tests/node/test_*_faults.py): a private rclpy
Context carrying ``--ros-args`` for the node under test, spinning with a wall-clock limit."""
from __future__ import annotations

import time
from contextlib import contextmanager

import rclpy
from rclpy.executors import SingleThreadedExecutor

from ssm_common import spin


@contextmanager
def graph(make_node, *ros_args: str):
    """Yield ``(node, driver, executor, stop)``: the node under test built by
    ``make_node(context, stop)`` in a private Context initialised with ``ros_args``, and a
    driver node for the test's publishers and subscriptions. Everything is torn down after."""
    ctx = rclpy.Context()
    rclpy.init(args=['fault_test', '--ros-args', *ros_args], context=ctx)
    stop = spin.StopFlag()
    node = driver = None
    ex = SingleThreadedExecutor(context=ctx)
    try:
        node = make_node(ctx, stop)
        driver = rclpy.create_node('fault_driver', context=ctx, start_parameter_services=False)
        ex.add_node(node)
        ex.add_node(driver)
        yield node, driver, ex, stop
    finally:
        ex.shutdown(timeout_sec=1.0)
        for n in (node, driver):
            if n is not None:
                n.destroy_node()
        rclpy.try_shutdown(context=ctx)


def spin_until(ex, condition, what: str, limit_s: float = 20.0) -> float:
    """Spin until ``condition()``; fail (never hang) after ``limit_s``. Returns the wait [s]."""
    t0 = time.monotonic()
    while not condition():
        assert time.monotonic() - t0 < limit_s, f'gave up after {limit_s} s waiting for {what}'
        ex.spin_once(timeout_sec=0.02)
    return time.monotonic() - t0


def spin_for(ex, seconds: float) -> None:
    """Spin for a fixed wall time (to let messages that should *not* have an effect arrive)."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.02)


def matched(*endpoints) -> bool:
    """True when every publisher has a subscriber and every subscription a publisher."""
    for e in endpoints:
        count = e.get_subscription_count() if hasattr(e, 'get_subscription_count') else \
            e.get_publisher_count()
        if count == 0:
            return False
    return True
