"""Benchmark of the renderer: microseconds per frame on this machine.

    source scripts/lib/bootstrap.sh && python -m ssm_bench.render [--frames 3000]

Renders frames along a lap (default optics), best of 5 repeats, for the plain renderer, with
tape gaps, and with all sensor effects on; wall-clock and process CPU time (the CPU figure
is the cost of the code itself on a machine shared with other jobs). A measurement to
read, not a test.
"""
from __future__ import annotations

import argparse
import math
import time

from ssm_camera.core.camera import CameraModel
from ssm_camera.core.params import CameraParams
from ssm_camera.core.render import Renderer
from ssm_vehicle_sim.core.course import Course


def time_render(renderer: Renderer, frames: int, repeats: int = 5) -> tuple[float, float]:
    """Best mean (wall, CPU) time per frame [us] over ``repeats`` passes of ``frames`` lap poses."""
    course = renderer.course
    lf = renderer.model.arm_offset
    poses = []
    for i in range(frames):
        x, y, h = course.pose_at(course.lap_length * i / frames)
        poses.append((x - lf * math.cos(h), y - lf * math.sin(h), h, 0.1))
    wall = cpu = math.inf
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        for k, pose in enumerate(poses):
            renderer.render(*pose, stamp_ns=k * 1_000_000)
        wall = min(wall, (time.perf_counter() - w0) / frames)
        cpu = min(cpu, (time.process_time() - c0) / frames)
    return wall * 1e6, cpu * 1e6


def main(argv: list[str] | None = None) -> None:
    """Print us/frame for the renderer variants."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--frames', type=int, default=3000)
    args = ap.parse_args(argv)
    course = Course()
    cases = {
        'render (default)': Renderer(course, CameraModel(CameraParams())),
        'render with 2 tape gaps': Renderer(Course(gaps=((0.3, 0.5), (2.0, 2.1))),
                                            CameraModel(CameraParams())),
        'render with noise+blur+gain': Renderer(course, CameraModel(CameraParams(
            noise_sigma=2.0, blur_sigma=0.7, gain=1.1))),
    }
    for name, renderer in cases.items():
        wall, cpu = time_render(renderer, args.frames)
        print(f'{name:30s} wall {wall:7.1f} us/frame   cpu {cpu:7.1f} us/frame')


if __name__ == '__main__':
    main()
