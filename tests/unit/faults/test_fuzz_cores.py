"""Issue 7 "Fuzzing": the message-facing cores under NaN, inf, huge, empty and malformed
input (hypothesis). Each either raises its package's documented exception or returns output
within its documented bounds; nothing else (no crash, no hang, no NaN command).

Cores: image decoding (serialized CDR through ``ssm_common.raw_cdr.read_image`` and
``ssm_controller.core.session.image_array``) + detection + control law, command parsing (serialized
CDR through ``ssm_vehicle_sim.node.command_from_cdr``) + schedule + plant step, state
feeding of the mocap emulator, the camera renderer, CDR stamp reading, scenario loading.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Image, JointState

from ssm_camera.core.camera import CameraModel
from ssm_camera.core.errors import CameraError
from ssm_camera.core.params import CameraParams
from ssm_camera.core.render import Renderer
from ssm_common import raw_cdr
from ssm_controller.core.errors import ControllerError
from ssm_controller.core.law import SsmController
from ssm_controller.core.params import ControllerParams
from ssm_controller.core.session import image_array
from ssm_mocap.core import MocapEmulator, MocapError, MocapParams
from ssm_bringup import scenario as scn
from ssm_common.raw_cdr import CdrDecodeError, clock_ns
from ssm_vehicle_sim.core.errors import CommandError, SimError
from ssm_vehicle_sim.core.params import VehicleSimParams
from ssm_vehicle_sim.core.plant import Plant
from ssm_vehicle_sim.core.schedule import CommandSchedule
from ssm_vehicle_sim.node import command_from_cdr

FUZZ = settings(max_examples=150, deadline=None, derandomize=True,  # reproducible in CI
                suppress_health_check=[HealthCheck.too_slow])

nasty_floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e308, -1e308, 5e-324, math.nan, math.inf, -math.inf, 1e12]),
    st.floats(min_value=-2.0, max_value=2.0))


# --- image decoding, detection, control law ------------------------------------------
@st.composite
def images(draw) -> Image:
    img = Image()
    img.encoding = draw(st.sampled_from(['mono8', 'mono8', 'mono16', 'rgb8', 'bgr8', '', 'MONO8',
                                         '\u00e9\u00e9', 'mono8\0']))
    img.width = draw(st.sampled_from([0, 1, 64, 127, 128, 129, 256, 2**31 - 1]))
    img.height = draw(st.sampled_from([0, 1, 64, 128, 129, 2**31 - 1]))
    img.step = draw(st.sampled_from([0, img.width, img.width * 2, img.width + 3, 2**32 - 1]))
    size = draw(st.sampled_from([0, 1, 128 * 128 - 1, 128 * 128, 128 * 129, 64 * 64]))
    fill = draw(st.sampled_from(['zeros', 'white', 'noise', 'stripe']))
    data = np.zeros(size, np.uint8)
    if fill == 'white':
        data[:] = 255
    elif fill == 'noise':
        data[:] = np.random.default_rng(size).integers(0, 256, size)
    elif fill == 'stripe' and size:
        data[(np.arange(size) % 128 > 60) & (np.arange(size) % 128 < 68)] = 230
    img.data = data.tobytes()
    return img


@FUZZ
@given(img=images(), arm=nasty_floats, steer=nasty_floats, dt=st.integers(-5, 5))
def test_image_decoding_and_control_law_never_crash_and_commands_stay_bounded(img, arm, steer, dt):
    p = ControllerParams()
    law = SsmController(p)
    law.on_frame(1_000_000, np.zeros((128, 128), np.uint8), 0.0, 0.0)  # a previous frame
    try:
        arr = image_array(raw_cdr.read_image(serialize_message(img)))
        out = law.on_frame(1_000_000 + dt * 1_000_000, arr, arm, steer)
    except ControllerError:
        return
    c = out.command
    assert math.isfinite(c.arm_target) and abs(c.arm_target) <= p.arm_limit + 1e-12
    assert math.isfinite(c.steer_target) and abs(c.steer_target) <= p.steer_limit + 1e-12
    assert 0.0 <= c.drive <= 1.0


@FUZZ
@given(shape=st.sampled_from([(0,), (0, 0), (128,), (128, 128), (128, 128, 3), (127, 128), (1, 1),
                              (128, 128, 1), (4096, 4096)]),
       dtype=st.sampled_from([np.uint8, np.uint16, np.float32, np.float64, np.int8, bool]),
       value=nasty_floats)
def test_detector_input_of_any_shape_and_dtype(shape, dtype, value):
    law = SsmController(ControllerParams())
    with np.errstate(all='ignore'):
        arr = np.full(shape, 0 if not math.isfinite(value) else value).astype(dtype)
    try:
        out = law.on_frame(0, arr, 0.0, 0.0)
    except ControllerError:
        return
    d = out.detection
    assert 0.0 <= d.quality <= 1.0
    assert not d.found or (math.isfinite(d.bearing) and abs(d.bearing) < math.pi)


# --- command parsing, schedule, plant ---------------------------------------------------
joint_names = st.lists(st.sampled_from(['camera_arm', 'rear_steer', 'rear_drive', '', 'x',
                                        'camera_arm ']), max_size=5)


@FUZZ
@given(names=joint_names, values=st.lists(nasty_floats, max_size=6),
       sec=st.integers(0, 2**31 - 1), nsec=st.integers(0, 999_999_999))
def test_command_parsing_schedule_and_plant_never_crash(names, values, sec, nsec):
    msg = JointState()
    msg.name = names
    msg.position = values
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nsec
    try:
        t_ns, cmd = command_from_cdr(serialize_message(msg))
    except SimError:
        return
    assert t_ns == sec * 1_000_000_000 + nsec
    for v in (cmd.arm_target, cmd.steer_target, cmd.drive):
        assert math.isfinite(v)
    assert 0.0 <= cmd.drive <= 1.0
    sched = CommandSchedule(1)
    try:
        sched.add(t_ns // 1_000_000, cmd)
    except SimError:
        return
    plant = _plant()
    try:
        for _ in range(3):
            plant.step(cmd)
    except SimError:
        return
    out = plant.output()
    assert all(math.isfinite(v) for v in (out.x, out.y, out.theta, out.vx, out.vy, out.omega))
    assert abs(out.arm_angle) < 2 and abs(out.steer_angle) < 2  # actuators saturate


_PLANT = {}


def _plant() -> Plant:
    if 'params' not in _PLANT:
        _PLANT['params'] = VehicleSimParams()
    return Plant(_PLANT['params'])


@FUZZ
@given(j=st.one_of(st.integers(-10, 10**18), st.floats(allow_nan=True), st.none(), st.text(max_size=3)))
def test_schedule_refuses_bad_frame_indices_with_its_error(j):
    sched = CommandSchedule(1)
    from ssm_vehicle_sim.core.plant import Command
    valid = isinstance(j, int) and not isinstance(j, bool) and j >= 0
    if valid:  # a good index is stored (a fresh schedule: nothing in use, no duplicate)
        assert sched.add(j, Command(0.0, 0.0, 1.0)) is True
        assert sched.received == 1
    else:      # a bad one is refused with the core's error naming it, and nothing is stored
        with pytest.raises(CommandError, match='command frame index must be an integer >= 0'):
            sched.add(j, Command(0.0, 0.0, 1.0))
        assert sched.received == 0


# --- mocap state feeding -------------------------------------------------------------------
@FUZZ
@given(states=st.lists(st.tuples(st.integers(-3, 40), nasty_floats, nasty_floats, nasty_floats,
                                 nasty_floats, nasty_floats, nasty_floats), min_size=1, max_size=30))
def test_mocap_feeding_never_crashes_and_samples_stay_in_the_volume(states):
    p = MocapParams()
    emu = MocapEmulator(p, seed=1)
    lo = np.array(p.volume_min) - p.noise_limit
    hi = np.array(p.volume_max) + p.noise_limit
    t = 0
    for dk, *s in states:
        t += dk * 1_000_000
        try:
            samples = emu.feed(t, *s)
        except MocapError:
            continue
        for sample in samples:
            pos = np.asarray(sample.positions)
            assert pos.shape == (2, 3)
            for row in pos:
                assert np.isnan(row).all() or (np.isfinite(row).all() and (row >= lo).all()
                                               and (row <= hi).all()), row


# --- camera renderer ---------------------------------------------------------------------------
_RENDER = {}


@FUZZ
@given(x=nasty_floats, y=nasty_floats, arm=nasty_floats,
       theta=st.floats(min_value=-math.pi, max_value=math.pi))  # the node's yaw from a quaternion
def test_renderer_gives_a_128x128_frame_or_its_error(x, y, theta, arm):
    if 'r' not in _RENDER:
        p = CameraParams()
        _RENDER['r'] = Renderer(p.course.build(), CameraModel(p))
    try:
        frame = _RENDER['r'].render(x, y, theta, arm, stamp_ns=0)
    except CameraError:
        return
    assert frame.shape == (128, 128) and frame.dtype == np.uint8


# --- CDR stamps and scenario files --------------------------------------------------------------
@FUZZ
@given(data=st.binary(max_size=40))
def test_cdr_stamp_reading_raises_only_its_decode_error(data):
    # the recorder's stamp reader: a bad message is counted, never a crash of another kind
    try:
        t = clock_ns(data)
    except CdrDecodeError:
        return
    assert isinstance(t, int)


yaml_fragments = st.sampled_from([
    'controller:', '  ros__parameters:', '    kp: 1.0', '    kp: .nan', '    kp: [1, 2]', '    kp: "x"',
    '    kp: 1e400', '    kp: -.inf', '    kpp: 1', '/**:', 'vehicle_sim:', '    sim:', '      duration: 2',
    '      physics_step: 0', '\t', '  - a', '{', '}', ': :', '&a *a', '!!python/object:os.system',
    '    seed: 99999999999999999999999', 'camera: 3', '', '---', '...', '%YAML 9.9', 'null:',
    '    ros__parameters: {}', '\x00', '\ufeff', '    kp: 0x10', '  ros__parameters: [1]'])


@FUZZ
@given(lines=st.lists(yaml_fragments, max_size=12))
def test_scenario_loading_raises_only_scenario_error(tmp_path_factory, lines):
    path = tmp_path_factory.mktemp('fz') / 'fuzz.yaml'
    path.write_text('\n'.join(lines) + '\n', encoding='utf-8')
    from ssm_bringup import graph as graph_desc
    nodes = graph_desc.load_graph()
    try:
        s = scn.load(path)
        scn.check(s, nodes, {n.name: {} for n in nodes})
    except scn.ScenarioError as exc:
        assert str(path) in str(exc), exc  # names the file


# --- hand-read odometry CDR (camera and mocap subscribe raw) ------------------------------------
@FUZZ
@given(data=st.one_of(st.binary(max_size=400),
                      st.builds(lambda head, tail: b'\x00\x01\x00\x00' + head + tail,
                                st.binary(min_size=8, max_size=8), st.binary(max_size=400))))
def test_odometry_cdr_reading_raises_only_its_decode_error(data):
    from ssm_common import odom_cdr
    try:
        t_ns, pose, twist = odom_cdr.read(data)
    except odom_cdr.OdomDecodeError:
        return
    assert isinstance(t_ns, int) and len(pose) == 7 and len(twist) == 6
