"""Analytic vehicle motions for the mocap tests: exact states and exact marker positions."""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Iterable

import numpy as np

from ssm_mocap.core import MarkerSample, MocapEmulator, MocapParams

#: The course's left semicircle: centre (-0.5, 0) m, radius 0.5 m, start A = (-0.5, -0.5) m.
CENTRE = (-0.5, 0.0)
RADIUS = 0.5
SPEED = 2.0

State = tuple[float, float, float, float, float, float]  # x, y, theta, vx, vy, omega


def circle_state(t: float, speed: float = SPEED, radius: float = RADIUS) -> State:
    """CG state at ``t`` [s] on the circle, counter-clockwise, heading along the tangent."""
    omega = speed / radius
    theta = omega * t
    c, s = math.cos(theta), math.sin(theta)
    return (CENTRE[0] + radius * s, CENTRE[1] - radius * c, theta, speed * c, speed * s, omega)


def markers_of(state: State, params: MocapParams) -> np.ndarray:
    """Exact marker positions (2, 3) [m] of a CG state (front, rear)."""
    x, y, theta = state[:3]
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[x + params.vehicle.l_f * c, y + params.vehicle.l_f * s, params.marker_height],
                     [x - params.vehicle.l_r * c, y - params.vehicle.l_r * s, params.marker_height]])


def quiet(params: MocapParams | None = None, **changes: object) -> MocapParams:
    """Parameters without measuring error (and with ``changes`` applied)."""
    return replace(params or MocapParams(), noise_sigma=0.0, **changes)


def run(emulator: MocapEmulator, stamps_ns: Iterable[int], motion=circle_state) -> list[MarkerSample]:
    """Feed the states of ``motion`` at the given stamps [ns]; return all samples."""
    out: list[MarkerSample] = []
    for t_ns in stamps_ns:
        out.extend(emulator.feed(t_ns, *motion(t_ns / 1e9)))
    return out


def circle_run(params: MocapParams, n_states: int, seed: int | None = None) -> list[MarkerSample]:
    """States k = 0..n_states-1 at 1 kHz on the circle, through a fresh emulator."""
    return run(MocapEmulator(params, seed), (k * 1_000_000 for k in range(n_states)))


def truth_at(samples: list[MarkerSample], params: MocapParams, motion=circle_state) -> np.ndarray:
    """Exact marker positions (len, 2, 3) [m] at the sample instants n / rate."""
    return np.array([markers_of(motion(s.n / params.sample_rate), params) for s in samples])


def positions(samples: list[MarkerSample]) -> np.ndarray:
    """Measured positions (len, 2, 3) [m]."""
    return np.array([s.positions for s in samples])
