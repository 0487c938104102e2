"""Lateral (cornering) force of one tyre: the measured quartics of eqs. (8)/(9), made physical.

The paper fits ``U(beta) = c4 beta^4 + c3 beta^3 + c2 beta^2 + c1 beta + c0`` (beta in degrees,
force in newtons per tyre) to measurements over positive slip angles. As printed the curve is
neither zero at zero nor odd, and the quartic turns down beyond its fitted range. The model
used here (NOTES.md, Tyre model):

* remove the offset: ``U(beta) - U(0)``;
* extend as an odd function: ``sign(beta) (U(|beta|) - U(0))``;
* saturate: for ``|beta| > beta_fit_max`` hold the value at ``beta_fit_max``.

The axle force of eqs. (13)/(14), ``-tyres x mu x U_static(beta)``, opposes the slip angle
(eq. 7 sign), so a positive slip angle (velocity left of the wheel heading) gives a force
to the right.
"""
from __future__ import annotations

import math
from typing import Sequence

from ssm_vehicle_sim.core.errors import SimError

DEG_PER_RAD = 180.0 / math.pi


class TyreCurve:
    """Odd, offset-free, saturated lateral force curve of one tyre.

    Args:
        coefficients: ``(c4, c3, c2, c1, c0)`` of the fitted quartic [N/deg^n].
        beta_fit_max: end of the fitted range [deg]; the force is constant beyond it.
    """

    def __init__(self, coefficients: Sequence[float], beta_fit_max: float) -> None:
        if len(coefficients) != 5:
            raise SimError(f'tyre curve needs 5 coefficients (beta^4 .. beta^0), got {len(coefficients)}')
        if not beta_fit_max > 0.0:
            raise SimError(f'tyre beta_fit_max must be positive [deg], got {beta_fit_max}')
        self.c4, self.c3, self.c2, self.c1, self.c0 = (float(c) for c in coefficients)
        self.beta_fit_max = float(beta_fit_max)
        self.saturation_force = self.polynomial(self.beta_fit_max) - self.c0

    def polynomial(self, beta_deg: float) -> float:
        """The printed fit U(beta) [N] at ``beta_deg`` [deg], offset included."""
        b = beta_deg
        return (((self.c4 * b + self.c3) * b + self.c2) * b + self.c1) * b + self.c0

    def static_force(self, beta_deg: float) -> float:
        """U_static(beta) [N] of one tyre at slip angle ``beta_deg`` [deg] (odd, saturated)."""
        b = -beta_deg if beta_deg < 0.0 else beta_deg
        if b >= self.beta_fit_max:
            u = self.saturation_force
        else:
            u = (((self.c4 * b + self.c3) * b + self.c2) * b + self.c1) * b
        return -u if beta_deg < 0.0 else u

    def axle_force(self, beta: float, mu: float, tyres: int) -> float:
        """Cornering force of an axle along its lateral wheel axis [N] at slip ``beta`` [rad]:
        ``-tyres x mu x U_static(beta)`` (eqs. 7, 13, 14)."""
        return -tyres * mu * self.static_force(beta * DEG_PER_RAD)
