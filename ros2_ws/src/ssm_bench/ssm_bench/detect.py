"""Benchmark of tape detection and of one controller step: microseconds per frame.

    source scripts/lib/bootstrap.sh && python -m ssm_bench.detect [--frames 5000]

Uses synthetic frames (``synthetic``; nothing simulated): a stripe sweeping across the
image, with noise. Prints the best of 5 repeats as wall-clock and as process CPU time
(the CPU figure is the cost of the code itself on a machine shared with other jobs).
A measurement to read, not a test.
"""
from __future__ import annotations

import argparse
import math
import time
from typing import Callable

from ssm_controller.core.detect import TapeDetector
from ssm_controller.core.law import SsmController
from ssm_controller.core.params import ControllerParams, DetectParams
from ssm_controller.core.synthetic import stripe_frame
from ssm_common import jit


def best_of(fn: Callable[[int], object], frames: int, repeats: int = 5) -> tuple[float, float]:
    """Best (wall, CPU) mean time per call [us] of ``fn(i)`` for i in range(frames)."""
    wall = cpu = math.inf
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        for i in range(frames):
            fn(i)
        wall = min(wall, (time.perf_counter() - w0) / frames)
        cpu = min(cpu, (time.process_time() - c0) / frames)
    return wall * 1e6, cpu * 1e6


def main(argv: list[str] | None = None) -> None:
    """Print us/frame for detection (both fit orders) and a full controller step."""
    jit.activate(default=True)   # the cores as the headless loop runs them (SSM_JIT=0: not)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--frames', type=int, default=5000)
    args = ap.parse_args(argv)
    imgs = [stripe_frame(63.5 + 30.0 * math.sin(i / 5.0), angle=0.2 * math.cos(i / 7.0),
                         noise_sigma=2.0, seed=i) for i in range(64)]
    cases: dict[str, Callable[[int], object]] = {}
    for order in (2, 1):
        for mode in ('otsu', 'fixed'):
            det = TapeDetector(ControllerParams(detect=DetectParams(fit_order=order, threshold_mode=mode)))
            cases[f'detect fit_order={order} {mode}'] = lambda i, det=det: det.detect(imgs[i % 64])
    ctl = SsmController(ControllerParams())
    t0 = [0]

    def step(i: int) -> object:
        t0[0] += 1_000_000
        return ctl.on_frame(t0[0], imgs[i % 64], 0.01, -0.02)

    cases['controller on_frame (default)'] = step
    for name, fn in cases.items():
        wall, cpu = best_of(fn, args.frames)
        print(f'{name:32s} wall {wall:7.1f} us/frame   cpu {cpu:7.1f} us/frame')


if __name__ == '__main__':
    main()
