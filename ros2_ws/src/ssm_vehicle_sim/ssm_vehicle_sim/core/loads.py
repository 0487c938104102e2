"""Normal loads of the axles and wheels: statics and quasi-static load transfer (rigid body).

Used by ``tyre.model = 'physical'`` (docs/PHYSICS.md section 10). The body is rigid (no
suspension, no roll or pitch degree of freedom), so the loads follow from the moment balance
about the contact line at every instant ("quasi-static"):

* static, from the CG position: ``W_f0 = m g l_r / L``, ``W_r0 = m g l_f / L`` (sum ``m g``);
* longitudinal transfer: a net longitudinal ground force ``F_x`` (body axis a1, all axles)
  accelerates the CG at height H, so the pitch moment ``F_x H`` moves
  ``dW = F_x H / L`` from the front axle to the rear one;
* lateral transfer across an axle: the axle's lateral ground force ``F_y`` acts at the ground,
  the inertia force of the mass it carries at height H, so ``dW = F_y H / b`` moves from
  the inner to the outer wheel (each axle carries its own share; the split between axles
  of a rigid body without roll stiffness is the split of the lateral forces).

Loads are clamped at zero: a wheel (or axle) cannot pull the ground. The planar model does
not roll over; :func:`wheel_loads` reports ``lifted`` when an inner wheel's load reaches zero.
"""
from __future__ import annotations

from typing import NamedTuple

STANDARD_GRAVITY = 9.80665
"""g [m/s^2] (the paper's loads, 9.02 + 4.49 N for 1.378 kg, imply 9.80 m/s^2)."""


class WheelLoads(NamedTuple):
    """Normal loads of the two wheels of one axle [N]."""

    inner: float
    outer: float
    lifted: bool   # the inner wheel would need a negative load (held at 0)


def static_axle_loads(mass: float, l_f: float, l_r: float,
                      g: float = STANDARD_GRAVITY) -> tuple[float, float]:
    """``(W_f0, W_r0)`` [N]: static loads of a rigid body of ``mass`` [kg] on two axles at
    ``l_f``, ``l_r`` [m] from the CG (moment balance about each axle)."""
    wheelbase = l_f + l_r
    weight = mass * g
    return weight * l_r / wheelbase, weight * l_f / wheelbase


def longitudinal_transfer(force_long: float, cg_height: float, wheelbase: float) -> float:
    """Load moved from the front axle to the rear [N] by a net longitudinal ground force
    ``force_long`` [N] (forward positive) on a CG at ``cg_height`` [m]: ``F_x H / L``."""
    return force_long * cg_height / wheelbase


def axle_loads(static_front: float, static_rear: float, force_long: float, cg_height: float,
               wheelbase: float) -> tuple[float, float]:
    """``(W_f, W_r)`` [N] under a net longitudinal ground force ``force_long`` [N], each at
    least 0 (the sum stays ``W_f0 + W_r0`` while neither axle lifts)."""
    dw = force_long * cg_height / wheelbase
    front, rear = static_front - dw, static_rear + dw
    return (front if front > 0.0 else 0.0), (rear if rear > 0.0 else 0.0)


def wheel_loads(axle_load: float, lateral_force: float, cg_height: float,
                tread: float) -> WheelLoads:
    """Loads of the inner and outer wheel [N] of an axle carrying ``axle_load`` [N] and a
    lateral ground force of magnitude ``|lateral_force|`` [N]: ``W/2 -+ |F_y| H / b``."""
    dw = abs(lateral_force) * cg_height / tread
    half = 0.5 * axle_load
    if dw > half:
        return WheelLoads(0.0, axle_load, True)
    return WheelLoads(half - dw, half + dw, False)
