"""Variable kinetic friction model of the rear tyres (Table 3, Fig. 3): which case holds now.

Cases and their coefficients (``mu_s`` front cornering, ``mu_f`` rear cornering, ``mu_k`` rear
kinetic friction, ``D_r = W_r mu_k``, eq. 10):

1. **grip**  (0.9, 1, 0): until the drift trigger fires.
2. **drift** (0.72, 0.01, 0.01): exactly ``T_d`` (0.018 s), counted in integer nanoseconds.
3. **slip**  (0.72, 0.54, 0.81): until ``|beta_r| < end_of_slip_angle``, then back to case 1
   (the paper's case 4 "is identical to case 1"; it is reported as 1: 1 -> 2 -> 3 -> 1).

After a slip the drift trigger is *disarmed* until the grip model's demand has been below the
trigger once (:attr:`FrictionModel.armed`). The tyre curve is so stiff that slip ends while
the grip demand is still far above the Coulomb limit; re-arming at once would chain drift
after drift through a curve taken near the limit (docs/PHYSICS.md).

Drift trigger (the paper's "the cornering force must be smaller than the centrifugal
force"): the rear cornering force the grip model demands, ``|U_r(case 1)|``, exceeds
``drift_trigger_mu x W_r``, the Coulomb limit of the rear axle.

The plant calls :meth:`FrictionModel.update` once per physics substep, before the RK4 step,
so the case is constant over each RK4 step. With ``model = 'static'`` the case is 1 forever.
"""
from __future__ import annotations

from collections import deque
from typing import NamedTuple

from ssm_vehicle_sim.core.params import FrictionParams

GRIP, DRIFT, SLIP = 1, 2, 3
CASE_NAMES = {GRIP: 'grip', DRIFT: 'drift', SLIP: 'slip'}


class FrictionCoefficients(NamedTuple):
    """Coefficients of one friction case (dimensionless)."""

    mu_s: float
    mu_f: float
    mu_k: float


class Transition(NamedTuple):
    """A change of friction case at the start of the substep at ``t_ns`` [ns]."""

    t_ns: int
    from_case: int
    to_case: int


class FrictionModel:
    """State machine of the friction case (see module docstring).

    Args:
        params: the ``friction`` parameter group.
        rear_load: W_r, contact force of the rear axle [N].
        history: how many of the latest transitions to keep in :attr:`transitions`.
    """

    def __init__(self, params: FrictionParams, rear_load: float, history: int = 4096) -> None:
        self.variable = params.model == 'variable'
        self.table = {
            GRIP: FrictionCoefficients(params.case1_mu_s, params.case1_mu_f, params.case1_mu_k),
            DRIFT: FrictionCoefficients(params.case2_mu_s, params.case2_mu_f, params.case2_mu_k),
            SLIP: FrictionCoefficients(params.case3_mu_s, params.case3_mu_f, params.case3_mu_k),
        }
        self.drift_ns = int(round(params.drift_duration * 1e9))
        self.trigger_force = params.drift_trigger_mu * rear_load
        self.end_of_slip_angle = params.end_of_slip_angle
        self.case = GRIP
        self.case_start_ns = 0
        self.transitions: deque[Transition] = deque(maxlen=history)
        self.entries = {GRIP: 0, DRIFT: 0, SLIP: 0}
        self.armed = True
        self.rearmed_ns: int | None = None

    @property
    def coefficients(self) -> FrictionCoefficients:
        """Coefficients of the current case."""
        return self.table[self.case]

    @property
    def grip_mu_f(self) -> float:
        """Case 1 rear cornering compensation: the grip model the trigger compares against."""
        return self.table[GRIP].mu_f

    def update(self, t_ns: int, rear_grip_force: float, rear_slip: float) -> int:
        """Decide the case for the substep starting at ``t_ns`` [ns]; return it.

        Args:
            t_ns: start of the substep [ns].
            rear_grip_force: rear axle cornering force of the grip model (case 1 ``mu_f``) at
                the present state [N].
            rear_slip: rear slip angle at the present state [rad].

        At most one case transition happens per call. Re-arming the trigger (grip with the
        demand below the trigger) and firing it take separate calls.
        """
        if not self.variable:
            return self.case
        case = self.case
        demand_high = abs(rear_grip_force) > self.trigger_force
        if case == GRIP:
            if not self.armed:
                if not demand_high:
                    self.armed = True
                    self.rearmed_ns = t_ns
            elif demand_high:
                self._enter(DRIFT, t_ns)
        elif case == DRIFT:
            if t_ns - self.case_start_ns >= self.drift_ns:
                self._enter(SLIP, t_ns)
        elif abs(rear_slip) < self.end_of_slip_angle:
            self._enter(GRIP, t_ns)
            self.armed = not demand_high
            if self.armed:
                self.rearmed_ns = t_ns
        return self.case

    def _enter(self, case: int, t_ns: int) -> None:
        self.transitions.append(Transition(t_ns, self.case, case))
        self.entries[case] += 1
        self.case = case
        self.case_start_ns = t_ns
