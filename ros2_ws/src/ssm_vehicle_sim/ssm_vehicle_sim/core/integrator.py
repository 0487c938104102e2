"""Classical fourth-order Runge-Kutta step for the 6-component vehicle state.

Written out for six plain floats (no numpy): the plant takes ten of these steps per
simulated millisecond, so per-call overhead matters more than generality.
"""
from __future__ import annotations

from typing import Callable

from ssm_vehicle_sim.core.dynamics import State

Derivative = Callable[[State], State]


def rk4_step(f: Derivative, y: State, h: float) -> State:
    """State after one RK4 step of length ``h`` [s] from ``y`` under ``dy/dt = f(y)``."""
    y0, y1, y2, y3, y4, y5 = y
    h2 = 0.5 * h
    a0, a1, a2, a3, a4, a5 = f(y)
    b0, b1, b2, b3, b4, b5 = f((y0 + h2 * a0, y1 + h2 * a1, y2 + h2 * a2,
                                y3 + h2 * a3, y4 + h2 * a4, y5 + h2 * a5))
    c0, c1, c2, c3, c4, c5 = f((y0 + h2 * b0, y1 + h2 * b1, y2 + h2 * b2,
                                y3 + h2 * b3, y4 + h2 * b4, y5 + h2 * b5))
    d0, d1, d2, d3, d4, d5 = f((y0 + h * c0, y1 + h * c1, y2 + h * c2,
                                y3 + h * c3, y4 + h * c4, y5 + h * c5))
    h6 = h / 6.0
    return (y0 + h6 * (a0 + 2.0 * (b0 + c0) + d0),
            y1 + h6 * (a1 + 2.0 * (b1 + c1) + d1),
            y2 + h6 * (a2 + 2.0 * (b2 + c2) + d2),
            y3 + h6 * (a3 + 2.0 * (b3 + c3) + d3),
            y4 + h6 * (a4 + 2.0 * (b4 + c4) + d4),
            y5 + h6 * (a5 + 2.0 * (b5 + c5) + d5))
