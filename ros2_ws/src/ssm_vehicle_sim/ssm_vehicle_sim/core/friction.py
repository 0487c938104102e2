"""Variable kinetic friction model of the rear tyres (Table 3, Fig. 3): which case holds now.

Cases and their coefficients (``mu_s`` front cornering, ``mu_f`` rear cornering, ``mu_k`` rear
kinetic friction, ``D_r = W_r mu_k``, eq. 10):

1. **grip**  (0.9, 1, 0): until the drift trigger fires.
2. **drift** (0.72, 0.01, 0.01): exactly ``T_d`` (0.018 s), counted in integer nanoseconds.
3. **slip**  (0.72, 0.54, 0.81): until ``|beta_r| < end_of_slip_angle`` *and* the grip model's
   demand is within the trigger force, then back to case 1 (the paper's case 4 "is
   identical to case 1"; it is reported as 1: 1 -> 2 -> 3 -> 1).

Drift trigger (the paper's "the cornering force must be smaller than the centrifugal
force"): the rear cornering force the grip model demands, ``|U_r(case 1)|``, exceeds
``drift_trigger_mu x W_r``, the Coulomb limit of the rear axle.

End of slip: the paper's "when the slip angle becomes small, the vehicle stops slipping
(Case 3) and only static friction is involved (Case 4)". Static friction is "involved" only
if it can hold the axle: the grip model's demand must be within the trigger force, the same
limit that started the drift. So case 1 is entered only where the trigger would not fire,
and in case 1 the rear cornering force never exceeds the trigger force by more than its
growth within one substep. (Until issue 14 the slip ended on the slip angle alone and the
trigger was disarmed until the demand fell; the rear then gave up to about 2 W_r for
50-150 ms after every slip, more grip after a slide than before it. docs/PHYSICS.md, 4.)

The plant calls :meth:`FrictionModel.update` once per physics substep, before the RK4 step,
so the case is constant over each RK4 step. With ``model = 'static'`` the case is 1 forever.
"""
from __future__ import annotations

from collections import deque
from typing import NamedTuple

from ssm_vehicle_sim.core.params import FrictionParams, VehicleSimParams
from ssm_vehicle_sim.core.tyre import TyreCurve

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


def next_case(variable: bool, case: int, case_start_ns: int, t_ns: int, rear_grip_force: float,
              rear_slip: float, trigger_force: float, drift_ns: int,
              end_of_slip_angle: float) -> int:
    """The case for the substep starting at ``t_ns`` [ns], from the case that holds and began
    at ``case_start_ns`` [ns] (at most one transition; see the module docstring).

    Plain scalars in and out, so that the compiled substep (``core.body_step``) calls this
    very function; :meth:`FrictionModel.update` is its interpreted caller.
    """
    if not variable:
        return case
    demand_high = abs(rear_grip_force) > trigger_force
    if case == GRIP:
        if demand_high:
            return DRIFT
    elif case == DRIFT:
        if t_ns - case_start_ns >= drift_ns:
            return SLIP
    elif abs(rear_slip) < end_of_slip_angle and not demand_high:
        return GRIP
    return case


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

    @property
    def coefficients(self) -> FrictionCoefficients:
        """Coefficients of the current case."""
        return self.table[self.case]

    @property
    def armed(self) -> bool:
        """Whether the drift trigger may fire in case 1: always, since case 1 is entered only
        with the demand within the trigger force (kept for ``PlantOutput.drift_armed``)."""
        return True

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

        At most one case transition happens per call.
        """
        case = next_case(self.variable, self.case, self.case_start_ns, t_ns, rear_grip_force,
                         rear_slip, self.trigger_force, self.drift_ns, self.end_of_slip_angle)
        if case != self.case:
            self._enter(case, t_ns)
        return case

    def _enter(self, case: int, t_ns: int) -> None:
        self.transitions.append(Transition(t_ns, self.case, case))
        self.entries[case] += 1
        self.case = case
        self.case_start_ns = t_ns


class PaperLimits:
    """Normal loads and the largest lateral forces the paper model can deliver, per case.

    Loads: W_f, W_r (constant: the paper has no load transfer). Front: ``tyres x mu_s x``
    the curve's saturation force (the paper gives the front no Coulomb limit). Rear: the
    trigger force ``drift_trigger_mu x W_r`` in case 1 of the variable model (a larger demand
    starts a drift), else ``tyres x mu_f x`` the curve's saturation force (cases 2 and 3, and
    the static model).

    Args:
        params: validated parameters (``vehicle`` loads, ``tyre`` curves).
        friction: the plant's friction model (its case table, trigger force and model).
    """

    def __init__(self, params: VehicleSimParams, friction: FrictionModel) -> None:
        t = params.tyre
        front = TyreCurve(t.front_coefficients, t.beta_fit_max).saturation_force
        rear = TyreCurve(t.rear_coefficients, t.beta_fit_max).saturation_force
        self.loads = (params.vehicle.front_load, params.vehicle.rear_load)
        self.variable = friction.variable
        self.trigger_force = friction.trigger_force
        self.front = {case: t.tyres_per_axle * c.mu_s * front for case, c in friction.table.items()}
        self.rear = {case: t.tyres_per_axle * c.mu_f * rear for case, c in friction.table.items()}

    def at(self, friction: FrictionModel) -> tuple[float, float, float, float]:
        """``(W_f, W_r, front limit, rear limit)`` [N] in the present case."""
        case = friction.case
        rear = self.trigger_force if (self.variable and case == GRIP) else self.rear[case]
        return self.loads[0], self.loads[1], self.front[case], rear
