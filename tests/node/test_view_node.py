"""The ``view`` node in process: its channels are its ``topics`` parameter, which
``scripts/view --topics`` / ``--all-topics`` set; a topic it cannot serve is refused, naming
the allowed ones (``scripts/view`` exits 2 with one line)."""
from __future__ import annotations

import subprocess
import sys

import pytest
import rclpy

from ssm_common.params import ParameterError
from ssm_view.cli import parser, ros_args
from ssm_view.core.params import LAYOUT_TOPICS, VIEWABLE_TOPICS

pytestmark = pytest.mark.node


def _channels(argv: list[str]) -> set[str]:
    """The channels a view node started with ``scripts/view ARGV`` (port 0) advertises."""
    from ssm_view.node import ViewNode
    ctx = rclpy.Context()
    rclpy.init(args=ros_args(parser().parse_args(argv + ['--port', '0'])), context=ctx)
    try:
        node = ViewNode(ctx)
        try:
            assert node.port > 0
            return set(node.channels)
        finally:
            node.close()
            node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)


def test_default_is_the_layouts_topics_and_the_options_choose_others():
    assert _channels([]) == set(LAYOUT_TOPICS)
    assert _channels(['--all-topics']) == set(VIEWABLE_TOPICS)
    assert _channels(['--topics', '/clock', '/ssm/controller/command']) == {
        '/clock', '/ssm/controller/command'}


def test_a_topic_it_cannot_serve_is_refused_naming_the_allowed_ones():
    with pytest.raises(ParameterError, match=r'/ssm/vehicle/odm cannot be served; allowed: /clock'):
        _channels(['--topics', '/ssm/vehicle/odm'])
    res = subprocess.run([sys.executable, '-m', 'ssm_view.cli', '--port', '0', '--topics',
                          '/ssm/vehicle/odm'], capture_output=True, text=True, timeout=60,
                         stdin=subprocess.DEVNULL)
    lines = [line for line in (res.stdout + res.stderr).splitlines() if line.strip()]
    assert res.returncode == 2, (res.returncode, lines)
    assert len(lines) == 1 and 'topics: /ssm/vehicle/odm cannot be served' in lines[0], lines
