"""Node ``controller`` in process (private Context): issue 7 "Bad messages", "Clock" and
"Bad parameters" (run time) for the controller.

Empty, wrong-sized, short and wrong-encoding images, non-finite joint angles and frames
older than the last one are refused and counted, logged at most once per second, and the
node keeps producing commands for good frames. ``set_parameters`` refuses an out-of-range,
NaN or inf gain naming the bound and keeps the old value; a read-only parameter is refused.
"""
from __future__ import annotations

import math

import pytest
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.parameter import Parameter
from sensor_msgs.msg import Image, JointState

from faults_support import graph, matched, spin_for, spin_until
from ssm_common import named_values, qos, stamps
from ssm_controller.node import ControllerNode

pytestmark = pytest.mark.node
MS = 1_000_000


def _image(t_ns: int, width=128, height=128, encoding='mono8', channels=1, nbytes=None) -> Image:
    img = Image()
    stamps.to_msg(t_ns, img.header.stamp)
    img.width, img.height, img.encoding = width, height, encoding
    img.step = width * channels
    img.data = bytes(height * width * channels if nbytes is None else nbytes)
    return img


def _joints(t_ns: int, arm=0.0, steer=0.0) -> JointState:
    return named_values.fill(named_values.make(('camera_arm', 'rear_steer')), t_ns, (arm, steer))


BAD = [
    ('empty', dict(width=0, height=0, nbytes=0), {}),
    ('wrong size', dict(width=64, height=64), {}),
    ('short data', dict(nbytes=1000), {}),
    ('rgb8', dict(encoding='rgb8', channels=3), {}),
    ('16-bit', dict(encoding='mono16', channels=2), {}),
    ('nan arm', {}, dict(arm=math.nan)),
    ('inf steer', {}, dict(steer=-math.inf)),
]


def _wired(driver, ex):
    """Publishers of frames and joint states and the stamps of the commands that come back,
    once DDS matched them: ``(pub_img, pub_js, commands)``."""
    commands: list[int] = []
    pub_img = driver.create_publisher(Image, '/ssm/camera/image_raw', qos.stream())
    pub_js = driver.create_publisher(JointState, '/ssm/vehicle/joint_states', qos.stream())
    sub = driver.create_subscription(JointState, '/ssm/controller/command',
                                     lambda m: commands.append(stamps.from_msg(m.header.stamp)),
                                     qos.stream())
    spin_until(ex, lambda: matched(pub_img, pub_js, sub), 'discovery')
    return pub_img, pub_js, commands


def test_bad_frames_are_refused_counted_throttled_and_the_node_goes_on(capfd):
    with graph(ControllerNode) as (node, driver, ex, stop):
        pub_img, pub_js, commands = _wired(driver, ex)
        for k, (_what, img_kw, js_kw) in enumerate(BAD):
            pub_js.publish(_joints(k * MS, **js_kw))
            pub_img.publish(_image(k * MS, **img_kw))
        spin_until(ex, lambda: node.rejected == len(BAD), f'{len(BAD)} rejections')
        assert commands == []
        good = len(BAD)
        pub_js.publish(_joints(good * MS))
        pub_img.publish(_image(good * MS))
        spin_until(ex, lambda: commands == [good * MS], 'a command for the good frame')
        # a frame older than the last one (clock went backwards) is refused loudly
        pub_js.publish(_joints(2 * MS))
        pub_img.publish(_image(2 * MS))
        spin_until(ex, lambda: node.rejected == len(BAD) + 1, 'the backwards frame refused')
        pub_js.publish(_joints((good + 1) * MS))
        pub_img.publish(_image((good + 1) * MS))
        spin_until(ex, lambda: len(commands) == 2, 'the next good frame')
        assert commands == [good * MS, (good + 1) * MS]
        assert not stop.event.is_set()
    err = capfd.readouterr().err
    refusals = [line for line in err.splitlines() if 'refused input' in line]
    # 8 refusals within well under a second: one log line (throttled to 1/s), naming the first
    assert 1 <= len(refusals) <= 2, refusals
    assert 'not mono8' in err or 'expected' in refusals[0]


def test_sync_latest_answers_a_frame_that_came_before_any_joint_state():
    """inputs.sync latest: the first frame may arrive before the first joint state (DDS
    gives no order between topics); it is answered when the joint state comes, else a
    lockstep plant would wait for its command until lockstep_timeout."""
    with graph(ControllerNode, '-p', 'inputs.sync:=latest') as (node, driver, ex, stop):
        pub_img, pub_js, commands = _wired(driver, ex)
        pub_img.publish(_image(0))
        spin_for(ex, 0.3)
        assert commands == []  # no joint state yet: nothing to steer with
        pub_js.publish(_joints(0))
        spin_until(ex, lambda: commands == [0], 'the command for frame 0')
        pub_img.publish(_image(MS))
        spin_until(ex, lambda: commands == [0, MS], 'the next frame, with the newest joints')
        assert not stop.event.is_set()


@pytest.mark.parametrize('value,needle', [
    # rclpy's own range check names the bound; ours refuses NaN / inf (rclpy lets them by)
    (7.5, 'kp out of range Min: 0.0, Max: 5.0'), (-1.0, 'kp out of range Min: 0.0, Max: 5.0'),
    (math.nan, 'kp out of range Min: 0.0, Max: 5.0'), (math.inf, 'kp out of range Min: 0.0, Max: 5.0'),
    ('high', 'expected \'Type.DOUBLE\''),
])
def test_run_time_change_of_kp_is_refused_with_the_bound_and_old_value_kept(value, needle):
    with graph(ControllerNode, '-p', 'kp:=0.8') as (node, _d, _ex, _stop):
        ptype = Parameter.Type.STRING if isinstance(value, str) else Parameter.Type.DOUBLE
        try:
            res = node.set_parameters([Parameter('kp', ptype, value)])[0]
            ok, reason = res.successful, res.reason
        except InvalidParameterTypeException as exc:  # rclpy refuses a wrong type by raising
            ok, reason = False, f'{type(exc).__name__}: {exc}'
        print(f'kp={value!r}: refused: {reason}')
        assert not ok
        assert needle in reason, reason
        assert node.params.kp == 0.8 and node.get_parameter('kp').value == 0.8
        ok = node.set_parameters([Parameter('kp', Parameter.Type.DOUBLE, 1.5)])[0]
        assert ok.successful and node.params.kp == 1.5 and node.session.core.params.kp == 1.5


def test_run_time_change_of_a_read_only_parameter_is_refused():
    with graph(ControllerNode) as (node, _d, _ex, _stop):
        before = node.params.steer_limit
        res = node.set_parameters([Parameter('steer_limit', Parameter.Type.DOUBLE, 0.3)])[0]
        assert not res.successful and 'read-only' in res.reason.lower(), res.reason
        assert node.params.steer_limit == before == node.get_parameter('steer_limit').value
