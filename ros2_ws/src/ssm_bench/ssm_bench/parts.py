"""Bench of the components, in-process: renderer, detector, plant, recorder, headless loop.

Every figure is measured on inputs a real run produces: the poses and frames come from a
headless run of the scenario (the same cores the nodes call). Times are wall-clock means
over the whole sample (``time.perf_counter``) and process CPU (``time.process_time``).
"""
from __future__ import annotations

import shutil
import time
from pathlib import Path

from ssm_controller.core.detect import TapeDetector
from ssm_bringup import headless
from ssm_bringup import graph as graph_desc
from ssm_vehicle_sim.core.plant import Command, Plant

STEP_NS = 1_000_000


def _timed(fn, n: int) -> tuple[float, float]:
    """(wall, CPU) mean [us] of ``fn(i)`` for i in range(n)."""
    w0, c0 = time.perf_counter(), time.process_time()
    for i in range(n):
        fn(i)
    return (time.perf_counter() - w0) / n * 1e6, (time.process_time() - c0) / n * 1e6


def components(scenario: str, duration: float, work_dir: Path, seed: int | None = 1) -> dict:
    """Figures: render/detect us per frame, plant us per sim ms, recorder msgs/s and MB/s."""
    resolved = headless.resolve_params(scenario, duration=duration, seed=seed)
    loop = headless.HeadlessLoop(resolved, keep_odom=False, keep_poses=True)
    loop.run()
    poses = loop.poses or []
    n = len(poses)
    renderer = loop.renderer
    frames = []

    def render(i):
        _t, x, y, th, arm, _s = poses[i]
        frames.append(renderer.render(x, y, th, arm, stamp_ns=poses[i][0]).copy())
    frames.clear()
    render_us, render_cpu = _timed(render, n)

    det = TapeDetector(resolved['controller'], loop.controller.detector.intrinsics)
    detect_us, detect_cpu = _timed(lambda i: det.detect(frames[i]), n)

    vp = resolved[graph_desc.PLANT]
    plant = Plant(vp)
    cmd = Command(0.0, 0.0, 1.0)
    steps = min(n, 2000)
    plant_us, plant_cpu = _timed(lambda i: plant.step(cmd if i == 0 else None), steps)
    # output() is cached per step: clear the cache to time the evaluation itself
    out_us, _ = _timed(lambda i: (setattr(plant, '_output', None), plant.output()), steps)

    rec = recorder_throughput(resolved, poses, frames, work_dir)
    return {'render_us_per_frame': round(render_us, 1), 'render_cpu_us': round(render_cpu, 1),
            'detect_us_per_frame': round(detect_us, 1), 'detect_cpu_us': round(detect_cpu, 1),
            'plant_us_per_sim_ms': round(plant_us, 1), 'plant_cpu_us_per_sim_ms': round(plant_cpu, 1),
            'plant_output_us': round(out_us, 1), **rec}


def _step_messages(poses, frames):
    """Serialized messages of every step, as the nodes publish them (CDR bytes)."""
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Image, JointState

    from ssm_common import named_values, stamps
    from ssm_vehicle_sim.core.plant import yaw_to_quaternion
    clock, odom, joints, img = Clock(), Odometry(), JointState(), Image()
    odom.header.frame_id, odom.child_frame_id = 'course', 'base_link'
    joints.name = ['camera_arm', 'rear_steer', 'front_steer']
    tyres = named_values.make(('a', 'b', 'c', 'd', 'e', 'f', 'g', 'h', 'i', 'j'))
    cmd = named_values.make(('camera_arm', 'rear_steer', 'rear_drive', 'front_steer'))
    img.height = img.width = img.step = 128
    img.encoding, img.header.frame_id = 'mono8', 'camera_optical'
    out = []
    for (t, x, y, th, arm, steer), frame in zip(poses, frames):
        stamps.to_msg(t, clock.clock)
        stamps.to_msg(t, odom.header.stamp)
        odom.pose.pose.position.x, odom.pose.pose.position.y = x, y
        q = odom.pose.pose.orientation
        q.x, q.y, q.z, q.w = yaw_to_quaternion(th)
        stamps.to_msg(t, joints.header.stamp)
        joints.position = [arm, steer, 0.0]
        joints.velocity = [0.0, 0.0, 0.0]
        stamps.to_msg(t, img.header.stamp)
        img.data = frame.tobytes()
        out.append([('/clock', serialize_message(clock)),
                    ('/ssm/vehicle/odom', serialize_message(odom)),
                    ('/ssm/vehicle/joint_states', serialize_message(joints)),
                    ('/ssm/vehicle/tyre_state', serialize_message(named_values.fill(tyres, t, [0.0] * 10))),
                    ('/ssm/camera/image_raw', serialize_message(img)),
                    ('/ssm/controller/command', serialize_message(named_values.fill(cmd, t, [0.0, 0.0, 1.0, 0.0])))])
    return out


def recorder_throughput(resolved, poses, frames, work_dir: Path) -> dict:
    """RecorderCore.on_message over the 1 kHz streams of the run: messages/s and MB/s."""
    from ssm_recorder.core import RecorderCore
    steps = _step_messages(poses[:2000], frames[:2000])
    bag = work_dir / 'recorder_bench_bag'
    shutil.rmtree(bag, ignore_errors=True)
    params = resolved['recorder']
    from dataclasses import replace
    core = RecorderCore(replace(params, output_dir=str(bag)))
    on_message = core.on_message
    n = nbytes = 0
    w0, c0 = time.perf_counter(), time.process_time()
    for step in steps:
        for topic, data in step:
            on_message(topic, data)
            n += 1
            nbytes += len(data)
    core.close()
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    shutil.rmtree(bag, ignore_errors=True)
    return {'recorder_msgs_per_s': round(n / wall), 'recorder_mb_per_s': round(nbytes / wall / 1e6, 1),
            'recorder_cpu_us_per_msg': round(cpu / n * 1e6, 2) if n else 0.0}


def headless_figures(scenario: str, duration: float, seed: int | None = 1) -> dict:
    """Real-time factor of the headless core loop (wall and CPU based)."""
    r = headless.run(scenario, duration=duration, seed=seed, keep_odom=False)
    return {'rtf': round(r.rtf, 3), 'rtf_cpu': round(r.sim_s / r.cpu_s, 3) if r.cpu_s else 0.0,
            'wall_s': round(r.wall_s, 3), 'us_per_step': round(r.wall_s / r.steps * 1e6, 1)}
