"""Closed loop without ROS: renderer -> detector/SSM law -> a simple kinematic rear-steer car.

Not the project's plant (that is ``ssm_vehicle_sim.core.plant``): a no-slip kinematic
bicycle with the front wheel unsteered and the rear wheel steered, driven at constant speed
at the front axle, with first-order, rate-limited arm and steering servos, an encoder-
quantised arm, the steering servo's dead time and one frame of control latency. It checks
that the camera, the detector and the SSM law close the loop with the right signs.
"""
from __future__ import annotations

import math
from collections import deque

import numpy as np

from ssm_camera.core.camera import CameraModel
from ssm_camera.core.params import CameraParams
from ssm_camera.core.render import Renderer
from ssm_controller.core.law import SsmController
from ssm_controller.core.params import ControllerParams
from ssm_vehicle_sim.core.course import Course

WHEELBASE, LF = 0.225, 0.075
STEP, SUB = 1e-3, 10


def _servo(angle: float, target: float, tau: float, rate: float, h: float) -> float:
    speed = max(-rate, min(rate, (target - angle) / tau))
    return angle + h * speed


def run_loop(speed: float, frames: int, start_lateral: float = 0.0, start_dtheta: float = 0.0):
    """Run ``frames`` frames; return per-frame arrays of the log of interest."""
    course = Course()
    renderer = Renderer(course, CameraModel(CameraParams()))
    ctl = SsmController(ControllerParams())
    px, py, th = course.start_x, course.start_y + start_lateral, start_dtheta  # front axle P
    arm = steer = 0.0
    cmd = (0.0, 0.0, 1.0)
    steer_queue: deque[float] = deque([0.0] * 4)      # 4 ms dead time of the steering servo
    enc = 2 * math.pi / 4096
    rows = []
    for k in range(frames):
        arm_meas = round(arm / enc) * enc
        img = renderer.render(px - LF * math.cos(th), py - LF * math.sin(th), th, arm)
        out = ctl.on_frame(k * 1_000_000, img, arm_meas, steer)
        rows.append((course.signed_distance(px, py), course.progress(px, py), arm, steer,
                     out.detection.found, ctl.state == 'lost'))
        steer_queue.append(cmd[1])
        steer_target = steer_queue.popleft()
        h = STEP / SUB
        for _ in range(SUB):                            # step k uses the command of frame k - 1
            arm = _servo(arm, cmd[0], 0.005, 20.0, h)
            steer = _servo(steer, steer_target, 0.02, 10.0, h)
            v = speed * cmd[2]
            th += h * (-v * math.tan(steer) / WHEELBASE)
            px += h * v * math.cos(th)
            py += h * v * math.sin(th)
        cmd = (out.command.arm_target, out.command.steer_target, out.command.drive)
    return np.array(rows, dtype=float)


def test_one_lap_at_top_speed_stays_on_the_tape():
    course = Course()
    frames = int(course.lap_length / 2.2 / 1e-3) + 20
    log = run_loop(2.2, frames)
    dist, prog, arm, steer, found, lost = log.T
    assert found.all() and not lost.any()
    assert np.max(np.abs(dist)) < 0.01                  # front axle within 1 cm of the centreline
    assert prog[-1] < 0.2 and np.max(prog) > 4.3        # went once round and past the start
    # steady cornering in the middle of the first curve: arm near asin(L / 2R), steer = -2 arm
    s1, s2, _, _ = course.segment_bounds()
    mid = (prog > s1 + 0.6) & (prog < s2 - 0.6)
    assert mid.sum() > 100
    phi = math.asin(0.225 / (2 * course.radius))
    assert abs(np.mean(arm[mid]) - phi) < math.radians(2.0)
    assert np.mean(steer[mid]) < 0.0 and abs(np.mean(steer[mid]) + 2 * np.mean(arm[mid])) < 0.01


def test_recovers_from_a_lateral_and_heading_error():
    log = run_loop(1.0, 600, start_lateral=0.02, start_dtheta=0.1)
    dist, _, _, _, found, lost = log.T
    assert found.all() and not lost.any()
    assert abs(dist[0]) > 0.015 and np.max(np.abs(dist[-100:])) < 0.003
