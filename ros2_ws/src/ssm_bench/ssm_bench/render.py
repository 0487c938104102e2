"""Benchmark of the renderer: microseconds per frame on this machine.

    source scripts/lib/bootstrap.sh && python -m ssm_bench.render [--frames 3000] [--only CASE]

Renders frames along a lap (default optics), best of 5 repeats, for the plain renderer, with
tape gaps, with all sensor effects on, and on course files (``s_bend`` of lines and arcs,
``ellipse`` of 400 polyline points: their distance field is built once, its build time and
size are printed); wall-clock and process CPU time (the CPU figure is the cost of the code
itself on a machine shared with other jobs). A measurement to read, not a test; the target
of issue 15 is a course file frame within 2x the oval's.
"""
from __future__ import annotations

import argparse
import math
import time

from ssm_camera.core.camera import CameraModel
from ssm_camera.core.params import CameraParams
from ssm_camera.core.render import Renderer
from ssm_vehicle_sim.core import course_file
from ssm_vehicle_sim.core.course import Course
from ssm_common import jit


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
    jit.activate(default=True)   # the cores as the headless loop runs them (SSM_JIT=0: not)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--frames', type=int, default=3000)
    ap.add_argument('--only', choices=('oval', 'gaps', 'effects', 's_bend', 'ellipse'),
                    help='one case alone (the oval, its gaps or sensor effects, or a course file)')
    args = ap.parse_args(argv)
    course = Course()
    cases = {}
    if args.only in (None, 'oval'):
        cases['render (default)'] = Renderer(course, CameraModel(CameraParams()))
    if args.only in (None, 'gaps'):
        cases['render with 2 tape gaps'] = Renderer(Course(gaps=((0.3, 0.5), (2.0, 2.1))),
                                                    CameraModel(CameraParams()))
    if args.only in (None, 'effects'):
        cases['render with noise+blur+gain'] = Renderer(course, CameraModel(CameraParams(
            noise_sigma=2.0, blur_sigma=0.7, gain=1.1)))
    for name in [n for n in ('s_bend', 'ellipse') if args.only in (None, n)]:
        t0 = time.perf_counter()
        renderer = Renderer(course_file.load(name), CameraModel(CameraParams()))
        f = renderer.field
        print(f'course file {name}: distance field {f.dist.shape[1]} x {f.dist.shape[0]} cells, '
              f'{f.nbytes / 2**20:.1f} MiB, loaded and built in {time.perf_counter() - t0:.2f} s')
        cases[f'render course file {name}'] = renderer
    for name, renderer in cases.items():
        wall, cpu = time_render(renderer, args.frames)
        print(f'{name:30s} wall {wall:7.1f} us/frame   cpu {cpu:7.1f} us/frame')


if __name__ == '__main__':
    main()
