"""Benchmark of the renderer: microseconds per frame on this machine.

    source scripts/lib/bootstrap.sh && python -m ssm_camera.core.bench [--frames 3000]

Renders frames along a lap (default optics), best of 5 repeats, for the plain renderer, with
tape gaps, and with all sensor effects on. A measurement to read, not a test.
"""
from __future__ import annotations

import argparse
import math
import time

from ssm_camera.core.camera import CameraModel
from ssm_camera.core.params import CameraParams
from ssm_camera.core.render import Renderer
from ssm_vehicle_sim.core.course import Course


def time_render(renderer: Renderer, frames: int, repeats: int = 5) -> float:
    """Best mean time per frame [us] over ``repeats`` passes of ``frames`` lap poses."""
    course = renderer.course
    lf = renderer.model.arm_offset
    poses = []
    for i in range(frames):
        x, y, h = course.pose_at(course.lap_length * i / frames)
        poses.append((x - lf * math.cos(h), y - lf * math.sin(h), h, 0.1))
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for k, pose in enumerate(poses):
            renderer.render(*pose, stamp_ns=k * 1_000_000)
        best = min(best, (time.perf_counter() - t0) / frames)
    return best * 1e6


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
        print(f'{name:30s} {time_render(renderer, args.frames):8.1f} us/frame')


if __name__ == '__main__':
    main()
