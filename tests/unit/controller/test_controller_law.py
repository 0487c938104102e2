"""SsmController: SSM sign conventions, gains, limits, tape-lost timings, log cadence, errors."""
from __future__ import annotations

import math
import struct

import numpy as np
import pytest

from ssm_controller.core.errors import ImageShapeError, MeasurementError, StampError
from ssm_controller.core.law import SsmController
from ssm_controller.core.params import ControllerParams
from ssm_controller.core.record import LOG_FIELDS, LogRecord
from ssm_controller.core.synthetic import blank_frame, stripe_frame

MS = 1_000_000
LEFT = stripe_frame(63.5 - 10.0)      # tape 10 px left of the centre
RIGHT = stripe_frame(63.5 + 10.0)
CENTRE = stripe_frame(63.5)
NONE = blank_frame()
B10 = math.atan(10.0 / 150.0 * math.hypot(0.12, 0.225) / 0.225)   # bearing of a 10 px offset


def test_tape_left_turns_the_arm_left_and_steers_minus_two_arm():
    ctl = SsmController(ControllerParams())
    out = ctl.on_frame(0, LEFT, 0.05, 0.0)
    assert out.detection.offset_px == pytest.approx(-10.0, abs=0.05)
    assert out.detection.bearing == pytest.approx(B10, abs=1e-3) and out.detection.bearing > 0
    assert out.command.arm_target == pytest.approx(0.05 + B10, abs=1e-3)   # kp = 1
    assert out.command.steer_target == pytest.approx(-2.0 * 0.05)          # eq. 1 on the measured arm
    assert out.command.drive == 1.0
    out = ctl.on_frame(MS, RIGHT, 0.05, 0.0)
    assert out.command.arm_target < 0.05
    assert out.command.steer_target == pytest.approx(-0.1)


def test_gains_ratio_and_limits():
    ctl = SsmController(ControllerParams(kp=0.5, rear_ratio=-3.0, arm_limit=0.1, steer_limit=0.2))
    out = ctl.on_frame(0, LEFT, 0.0, 0.0)
    assert out.command.arm_target == pytest.approx(0.5 * B10, abs=1e-3)
    out = ctl.on_frame(MS, LEFT, 0.09, 0.0)
    assert out.command.arm_target == 0.1                                   # clamped
    assert out.command.steer_target == pytest.approx(-0.2)                 # -3 x 0.09 clamped
    ctl.set_params(ControllerParams(kp=1.0, rear_ratio=-1.0))            # dynamic change
    out = ctl.on_frame(2 * MS, LEFT, 0.0, 0.0)
    assert out.command.arm_target == pytest.approx(B10, abs=1e-3)
    assert ctl.on_frame(3 * MS, CENTRE, 0.2, 0.0).command.steer_target == pytest.approx(-0.2)


def test_paper_car_leaves_the_front_axle_straight():
    """front_ratio = 0 (the default): the front target is exactly 0 whatever the arm does."""
    ctl = SsmController(ControllerParams())
    for k, arm in enumerate((0.0, 0.05, -0.3, 0.7)):
        assert ctl.on_frame(k * MS, LEFT, arm, 0.0).command.front_target == 0.0


@pytest.mark.parametrize('front_ratio, rear_ratio', [(2 / 3, 0.0), (0.5, -0.5), (0.0, -2.0)])
def test_each_axle_follows_its_own_ratio_of_the_measured_arm(front_ratio, rear_ratio):
    """front = front_ratio x arm, rear = rear_ratio x arm (the three mechanisms'
    ratios of docs/PHYSICS.md section 12), each clamped to its own limit."""
    ctl = SsmController(ControllerParams(front_ratio=front_ratio, rear_ratio=rear_ratio,
                                         front_steer_limit=0.3, steer_limit=0.2))
    c = ctl.on_frame(0, LEFT, 0.06, 0.0).command
    assert c.front_target == pytest.approx(front_ratio * 0.06, abs=1e-15)
    assert c.steer_target == pytest.approx(rear_ratio * 0.06, abs=1e-15)
    c = ctl.on_frame(MS, LEFT, 0.8, 0.0).command                # both beyond their limits
    assert c.front_target == pytest.approx(min(0.3, front_ratio * 0.8))
    assert c.steer_target == pytest.approx(max(-0.2, rear_ratio * 0.8))


def test_lost_tape_holds_the_front_target_too():
    ctl = SsmController(ControllerParams(front_ratio=0.5, rear_ratio=-0.5))
    ctl.on_frame(0, LEFT, 0.1, 0.0)
    for t in range(1, 52):
        out = ctl.on_frame(t * MS, NONE, 0.4, 0.0)
    assert ctl.state == 'lost' and out.command.drive == 0.0
    assert out.command.front_target == pytest.approx(0.2)     # 0.5 x 0.4, the last before lost
    out = ctl.on_frame(52 * MS, NONE, -0.3, 0.0)
    assert out.command.front_target == pytest.approx(0.2) and out.command.steer_target == pytest.approx(-0.2)


def test_derivative_term_is_filtered_bearing_rate():
    p = ControllerParams(kp=0.0, kd=0.01, derivative_tau=0.0)
    ctl = SsmController(p)
    assert ctl.on_frame(0, CENTRE, 0.0, 0.0).command.arm_target == 0.0     # no rate on frame 1
    out = ctl.on_frame(2 * MS, LEFT, 0.0, 0.0)
    b = out.detection.bearing
    assert out.command.arm_target == pytest.approx(0.01 * b / 0.002)
    # with a filter, the rate approaches the step response of a first-order low-pass
    ctl = SsmController(ControllerParams(kp=0.0, kd=0.01, derivative_tau=0.001))
    ctl.on_frame(0, CENTRE, 0.0, 0.0)
    out = ctl.on_frame(MS, LEFT, 0.0, 0.0)
    assert out.command.arm_target == pytest.approx(0.01 * 0.5 * b / 0.001)


def test_integral_term_accumulates_and_is_limited():
    ctl = SsmController(ControllerParams(kp=0.0, ki=10.0, integral_limit=0.05))
    outs = [ctl.on_frame(k * MS, LEFT, 0.0, 0.0) for k in range(3)]
    b = outs[0].detection.bearing
    assert outs[2].command.arm_target == pytest.approx(10.0 * 2 * 0.001 * b)
    for k in range(3, 200):
        out = ctl.on_frame(k * MS, LEFT, 0.0, 0.0)
    assert out.command.arm_target == pytest.approx(0.05)


def test_short_dropout_holds_the_arm_target_and_keeps_driving():
    ctl = SsmController(ControllerParams())
    first = ctl.on_frame(0, LEFT, 0.0, 0.0)
    for k in range(1, 51):                       # 50 ms without tape: not longer than the timeout
        out = ctl.on_frame(k * MS, NONE, 0.02, 0.0)
        assert out.command.arm_target == first.command.arm_target
        assert out.command.steer_target == pytest.approx(-0.04)   # steering still follows the arm
        assert out.command.drive == 1.0 and out.state is None
    assert ctl.state == 'tracking'


def test_lost_after_timeout_holds_and_stops_then_resumes_after_three_frames():
    ctl = SsmController(ControllerParams())
    assert ctl.on_frame(0, LEFT, 0.01, 0.0).state == 'tracking'          # initial state announced
    last = ctl.on_frame(10 * MS, LEFT, 0.03, 0.0)                        # last sighting at 10 ms
    for t in range(11, 61):
        assert ctl.on_frame(t * MS, NONE, 0.03, 0.0).state is None
    lost = ctl.on_frame(61 * MS, NONE, 0.07, 0.0)                        # 51 ms > 50 ms
    assert lost.state == 'lost' and lost.command.drive == 0.0
    assert lost.command.arm_target == last.command.arm_target
    assert lost.command.steer_target == pytest.approx(-0.06)             # held from before
    assert lost.log is None or lost.log.tape_lost == 1.0
    for t, img in ((62, NONE), (63, CENTRE), (64, CENTRE)):              # 2 good frames: still lost
        out = ctl.on_frame(t * MS, img, 0.2, 0.0)
        assert out.state is None and out.command.drive == 0.0
        assert out.command.steer_target == pytest.approx(-0.06)
        assert out.command.arm_target == last.command.arm_target
    back = ctl.on_frame(65 * MS, CENTRE, 0.2, 0.0)                       # third consecutive
    assert back.state == 'tracking' and back.command.drive == 1.0
    assert back.command.steer_target == pytest.approx(-0.4)
    assert back.command.arm_target == pytest.approx(0.2, abs=1e-3)


def test_interrupted_resume_starts_counting_again():
    ctl = SsmController(ControllerParams(lost_timeout=0.0, resume_frames=2))
    ctl.on_frame(0, CENTRE, 0.0, 0.0)
    assert ctl.on_frame(MS, NONE, 0.0, 0.0).state == 'lost'              # timeout 0: first miss
    assert ctl.on_frame(2 * MS, CENTRE, 0.0, 0.0).state is None
    assert ctl.on_frame(3 * MS, NONE, 0.0, 0.0).state is None
    assert ctl.on_frame(4 * MS, CENTRE, 0.0, 0.0).state is None
    assert ctl.on_frame(5 * MS, CENTRE, 0.0, 0.0).state == 'tracking'


def test_no_tape_from_the_start_times_out_from_the_first_frame():
    ctl = SsmController(ControllerParams())
    out = ctl.on_frame(7 * MS, NONE, 0.1, 0.0)
    assert out.state == 'tracking' and out.command.arm_target == 0.1    # holds the arm where it is
    for t in range(8, 58):
        assert ctl.on_frame(t * MS, NONE, 0.1, 0.0).command.drive == 1.0
    assert ctl.on_frame(58 * MS, NONE, 0.1, 0.0).state == 'lost'


def test_log_cadence_from_stamps():
    ctl = SsmController(ControllerParams())
    logged = [t for t in range(0, 45) if ctl.on_frame(t * MS, CENTRE, 0.0, 0.0).log is not None]
    assert logged == [0, 10, 20, 30, 40]
    ctl = SsmController(ControllerParams())
    stamps = [3, 7, 12, 19, 20, 31, 33, 52]
    logged = [t for t in stamps if ctl.on_frame(t * MS, CENTRE, 0.0, 0.0).log is not None]
    assert logged == [3, 12, 20, 31, 52]


def test_log_record_contents():
    ctl = SsmController(ControllerParams())
    out = ctl.on_frame(0, LEFT, 0.04, -0.05)
    rec = out.log
    assert isinstance(rec, LogRecord) and rec.t_ns == 0
    d = rec.as_dict()
    assert tuple(d) == LOG_FIELDS
    assert d['steer_target'] == pytest.approx(-0.08) and d['steer_measured'] == -0.05
    assert d['steer_error'] == pytest.approx(-0.08 - (-0.05))
    assert d['arm_angle'] == 0.04 and d['arm_target'] == out.command.arm_target
    assert d['tape_offset_px'] == pytest.approx(-10.0, abs=0.05)
    assert d['tape_bearing'] == out.detection.bearing and d['detection_quality'] == 1.0
    assert d['tape_lost'] == 0.0
    for t in range(1, 61):
        out = ctl.on_frame(t * MS, NONE, 0.0, 0.0)
    assert out.log is not None and out.log.tape_lost == 1.0             # 60 ms: lost, logged
    assert math.isnan(out.log.tape_offset_px) and out.log.detection_quality == 0.0


def _signature(outs) -> bytes:
    vals = []
    for o in outs:
        vals += [o.command.arm_target, o.command.steer_target, o.command.drive, o.detection.offset_px]
        vals += list(o.log.values()) if o.log else [-1.0]
    return struct.pack(f'{len(vals)}d', *vals)


def test_same_frames_same_outputs_bit_for_bit():
    frames = [stripe_frame(63.5 + 20 * math.sin(k / 9), angle=0.1 * math.cos(k / 5), noise_sigma=3.0,
                           seed=k) if k % 37 > 5 else NONE for k in range(300)]

    def run():
        ctl = SsmController(ControllerParams(kd=0.004, ki=2.0))
        return [ctl.on_frame(k * MS, img, 0.001 * (k % 50), -0.002 * (k % 30))
                for k, img in enumerate(frames)]

    assert _signature(run()) == _signature(run())


@pytest.mark.parametrize('stamp', [1.5e6, -1, True, None])
def test_bad_stamps_raise(stamp):
    with pytest.raises(StampError):
        SsmController(ControllerParams()).on_frame(stamp, CENTRE, 0.0, 0.0)


def test_stamps_must_increase():
    ctl = SsmController(ControllerParams())
    ctl.on_frame(5 * MS, CENTRE, 0.0, 0.0)
    with pytest.raises(StampError):
        ctl.on_frame(5 * MS, CENTRE, 0.0, 0.0)
    with pytest.raises(StampError):
        ctl.on_frame(4 * MS, CENTRE, 0.0, 0.0)
    ctl.on_frame(np.int64(6 * MS), CENTRE, 0.0, 0.0)


@pytest.mark.parametrize('arm, steer', [(float('nan'), 0.0), (0.0, float('inf')), ('0.1', 0.0)])
def test_bad_measurements_raise(arm, steer):
    with pytest.raises(MeasurementError):
        SsmController(ControllerParams()).on_frame(0, CENTRE, arm, steer)


def test_bad_image_raises_specific_error():
    with pytest.raises(ImageShapeError):
        SsmController(ControllerParams()).on_frame(0, np.zeros((120, 160), np.uint8), 0.0, 0.0)
