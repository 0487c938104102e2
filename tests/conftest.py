"""Test isolation shared by all tiers.

Every test process gets its own DDS domain (derived from its pid) and localhost-only
discovery, so parallel or leftover runs on the same machine never see each other's
topics. Node tests use a private rclpy ``Context`` (fixture ``ros_context``).
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

# helpers shared by several test folders (synthetic bags): importable by their module name
sys.path.insert(0, str(Path(__file__).resolve().parent / 'support'))

# Property tests: with CI set, hypothesis loads its built-in 'ci' profile (derandomize), so
# CI runs every property test on a fixed sequence of examples and a CI failure reproduces
# locally with CI=true; local runs keep exploring new examples. Their inputs must be
# deterministic too (see tests/support/bag_synth.py).

# 30..101: clear of the default 0 and of the low ids users pick, and below 102, whose
# Fast DDS ports (7400 + 250 * id + ...) would fall into Linux's ephemeral port range
# (32768-60999), where any outgoing socket may already hold one of them
_DOMAIN_FIRST, _DOMAIN_LAST = 30, 101


def _reserve_domain() -> tuple[int, object]:
    """A domain no other test process on this machine holds: the first free one from a
    pid-derived start, taken with the launcher's own lock files (ssm_bringup.domains), so
    two suites (or a suite and ./scripts/run --domain N) never share one. The lock lives as
    long as this process."""
    import fcntl
    import json
    import tempfile
    lock_dir = Path(tempfile.gettempdir()) / 'ssm-sim-domains'
    lock_dir.mkdir(parents=True, exist_ok=True)
    span = _DOMAIN_LAST - _DOMAIN_FIRST + 1
    for i in range(span):
        domain = _DOMAIN_FIRST + (os.getpid() + i) % span
        f = open(lock_dir / f'{domain}.lock', 'a+')
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        f.seek(0)
        f.truncate()
        f.write(json.dumps({'pid': os.getpid(), 'out': 'a pytest session'}))
        f.flush()
        return domain, f
    raise RuntimeError(f'every test domain {_DOMAIN_FIRST}..{_DOMAIN_LAST} is held by another '
                       f'test process; wait for them to end')


_DOMAIN, _DOMAIN_LOCK = _reserve_domain()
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
