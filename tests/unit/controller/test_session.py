"""``ControllerSession``, the controller's input path without ROS (the node and scripts/replay
run it): frames and joint states paired by ``inputs.sync``, each pair answered by the control
law, the answer's bytes a standard JointState that rosbags decodes; bad input refused with a
reason.

Oracle: a second ``SsmController`` fed the same (stamp, pixels, angles) directly, and rosbags
(not the project's CDR code) to read the serialized answer.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ssm_bag.writer import deserialize
from ssm_common import raw_cdr
from ssm_common.topics import COMMAND_NAMES
from ssm_controller.core.law import SsmController
from ssm_controller.core.params import ControllerParams
from ssm_controller.core.session import ControllerSession

MS = 1_000_000
FRAME = raw_cdr.ImageWriter('camera_optical', 128, 128, 'mono8')


def _pixels(k: int) -> np.ndarray:
    """A frame with a bright vertical stripe (the tape) a little right of the centre."""
    img = np.zeros((128, 128), np.uint8)
    img[:, 66 + k % 5:70 + k % 5] = 255
    return img


def _frame(k: int) -> bytes:
    return FRAME.pack(k * MS, _pixels(k).tobytes())


def _joints(k: int, arm: float, steer: float, names=('camera_arm', 'rear_steer')) -> bytes:
    return raw_cdr.JointStateWriter(names).pack(k * MS, (arm, steer)[:len(names)])


def _session(sync: str = 'exact'):
    p = ControllerParams()
    p = dataclasses.replace(p, inputs=dataclasses.replace(p.inputs, sync=sync))
    refused: list[str] = []
    return ControllerSession(p, refused.append), SsmController(p), refused


def _decoded(answer):
    msg = deserialize(answer.command, 'sensor_msgs/msg/JointState')
    t = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
    return t, list(msg.name), list(msg.position)


def _expected(core: SsmController, k: int, arm: float, steer: float):
    c = core.on_frame(k * MS, _pixels(k), arm, steer).command
    return [c.arm_target, c.steer_target, c.drive, c.front_target]


def test_exact_pairs_by_stamp_whichever_comes_first_and_answers_as_the_law_does():
    s, core, refused = _session('exact')
    answers = []
    for k in range(12):
        arm, steer = 0.01 * k, -0.02 * k
        first, second = ((s.on_joints, _joints(k, arm, steer)), (s.on_image, _frame(k)))
        if k % 2:  # odd steps: the frame first
            first, second = second, first
        assert first[0](first[1]) is None  # half a pair: no answer yet
        answer = second[0](second[1])
        assert answer is not None and answer.t_ns == k * MS
        t, names, position = _decoded(answer)
        assert (t, names) == (k * MS, list(COMMAND_NAMES))
        assert position == _expected(core, k, arm, steer)
        answers.append(answer)
    assert refused == []
    assert answers[0].state is not None and answers[0].log is not None  # first frame: both
    assert sum(a.log is not None for a in answers) == 2  # 10 ms log period: frames 0 and 10


def test_exact_refuses_a_frame_not_newer_than_the_last_paired_one():
    s, _, refused = _session('exact')
    s.on_joints(_joints(5, 0.0, 0.0))
    assert s.on_image(_frame(5)) is not None
    assert s.on_image(_frame(5)) is None and s.on_image(_frame(3)) is None
    assert len(refused) == 2 and all('is not newer than the last frame' in r for r in refused)


def test_latest_answers_a_frame_that_came_before_the_first_joint_state_when_it_comes():
    s, core, refused = _session('latest')
    assert s.on_image(_frame(0)) is None
    assert s.on_image(_frame(1)) is None  # the newest early frame is the one kept
    answer = s.on_joints(_joints(7, 0.05, -0.1))  # the joint state's own stamp does not matter
    assert answer is not None and answer.t_ns == 1 * MS
    assert _decoded(answer)[2] == _expected(core, 1, 0.05, -0.1)
    assert s.on_joints(_joints(8, 0.06, -0.12)) is None  # no frame waiting: nothing to answer
    later = s.on_image(_frame(2))  # answered at once with the newest joint state
    assert later is not None and _decoded(later)[2] == _expected(core, 2, 0.06, -0.12)
    assert refused == []


@pytest.mark.parametrize('feed,needle', [
    (lambda s: s.on_image(b'\x00\x01\x00\x00garbage'), 'Image'),
    (lambda s: s.on_joints(b'\x00\x01\x00\x00'), 'JointState'),
    (lambda s: s.on_joints(_joints(0, 0.1, 0.0, names=('camera_arm',))),
     'lacks camera_arm or rear_steer'),
    (lambda s: (s.on_joints(_joints(0, 0.0, 0.0)),
                s.on_image(raw_cdr.ImageWriter('c', 128, 128, 'rgb8', 3).pack(0, bytes(128 * 384)))),
     'is not mono8'),
])
def test_bad_input_is_refused_with_its_reason_and_answers_nothing(feed, needle):
    s, _, refused = _session('exact')
    out = feed(s)
    assert all(o is None for o in (out if isinstance(out, tuple) else (out,)))
    assert len(refused) == 1 and needle in refused[0], refused
