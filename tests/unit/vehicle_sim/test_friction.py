"""Variable kinetic friction: cases 1 -> 2 -> 3 -> 1, T_d exact in nanoseconds, static model."""
from __future__ import annotations

import math

import pytest

from ssm_vehicle_sim.core.friction import DRIFT, GRIP, SLIP, FrictionModel
from ssm_vehicle_sim.core.params import FrictionParams
from ssm_vehicle_sim.core.plant import Command, Plant

from .helpers import IDEAL_SERVOS, params, run

W_R = 4.49
DT_NS = 100_000


def feed(model: FrictionModel, t_ns: int, force: float, slip: float) -> int:
    return model.update(t_ns, force, slip)


def test_table3_coefficients():
    m = FrictionModel(FrictionParams(), W_R)
    assert m.table[GRIP] == (0.9, 1.0, 0.0)
    assert m.table[DRIFT] == (0.72, 0.01, 0.01)
    assert m.table[SLIP] == (0.72, 0.54, 0.81)
    assert m.drift_ns == 18_000_000


def test_state_machine_sequence_and_exact_drift_duration():
    m = FrictionModel(FrictionParams(), W_R)
    limit = FrictionParams().drift_trigger_mu * W_R
    cases = []
    for i in range(1000):
        t = i * DT_NS
        if i < 50:                       # grip, demand below the limit
            force, slip = 0.5 * limit, 0.02
        elif i < 400:                    # demand above the limit, big slip
            force, slip = 2.0 * limit, 0.3
        else:                            # slip angle back to small, demand low
            force, slip = 0.3 * limit, 0.01
        cases.append(feed(m, t, force, slip))
    assert cases[49] == GRIP and cases[50] == DRIFT
    assert cases.count(DRIFT) == 180            # 18 ms at 0.1 ms substeps, exactly
    assert cases[230] == SLIP and cases[399] == SLIP and cases[400] == GRIP
    assert [(tr.from_case, tr.to_case) for tr in m.transitions] == [(1, 2), (2, 3), (3, 1)]
    t12, t23 = m.transitions[0].t_ns, m.transitions[1].t_ns
    assert t23 - t12 == 18_000_000
    assert m.armed


def test_drift_duration_is_counted_in_nanoseconds_from_any_start():
    m = FrictionModel(FrictionParams(drift_duration=0.00123), W_R)
    t0 = 7_654_321
    feed(m, t0, 100.0, 0.3)
    assert m.case == DRIFT
    feed(m, t0 + 1_229_999, 100.0, 0.3)
    assert m.case == DRIFT
    feed(m, t0 + 1_230_000, 100.0, 0.3)
    assert m.case == SLIP


def test_slip_lasts_until_the_slip_angle_is_small_and_the_grip_demand_is_within_the_trigger():
    m = FrictionModel(FrictionParams(), W_R)
    limit = m.trigger_force
    feed(m, 0, 2 * limit, 0.3)                              # 1 -> 2
    feed(m, 18_000_000, 2 * limit, 0.3)                     # 2 -> 3
    feed(m, 18_100_000, 2 * limit, 0.05)                    # slip angle small, demand still high
    assert m.case == SLIP                                   # static friction could not hold it
    feed(m, 18_200_000, 0.5 * limit, 0.2)                   # demand low, slip angle still large
    assert m.case == SLIP
    feed(m, 18_300_000, 0.99 * limit, 0.05)                 # both: back to grip, trigger armed
    assert m.case == GRIP and m.armed
    feed(m, 18_400_000, 1.01 * limit, 0.05)                 # the next demand above the limit drifts
    assert m.case == DRIFT


def test_static_model_never_leaves_case_1():
    m = FrictionModel(FrictionParams(model='static'), W_R)
    for i in range(100):
        assert feed(m, i * DT_NS, 1000.0, 1.0) == GRIP
    assert not m.transitions


def _forced_drift(extra):
    """2 m/s straight, then the rear wheels are snapped to -0.5 rad for 30 ms and back."""
    plant = Plant(params({**IDEAL_SERVOS, **extra, 'initial.speed': 2.0}))

    def command(out):
        return Command(0.0, -0.5 if 10 <= out.k < 40 else 0.0, 1.0)

    return plant, run(plant, 200, command)


def _runs(values):
    """Run-length compression: [1, 1, 2, 2, 3, 1] -> [1, 2, 3, 1]."""
    return [v for i, v in enumerate(values) if i == 0 or values[i - 1] != v]


@pytest.mark.parametrize('extra, cycles', [({}, 1), ({'steer_servo.rate_limit': 20.0}, 2)],
                         ids=['snap', 'rate-limited: drifts steering in and out, mid-millisecond'])
def test_forced_drift_in_the_plant_goes_1_2_3_1_with_exact_td(extra, cycles):
    """Test 5."""
    plant, outs = _forced_drift(extra)
    trans = list(plant.friction.transitions)
    assert [(tr.from_case, tr.to_case) for tr in trans] == [(1, 2), (2, 3), (3, 1)] * cycles
    for n in range(cycles):
        start, end = trans[3 * n].t_ns, trans[3 * n + 1].t_ns
        assert end - start == 18_000_000                 # T_d, exact in integer ns
        assert start % DT_NS == 0                        # switches only at substep starts
    reported = [o.friction_case for o in outs]
    assert _runs(reported) == [1, 2, 3] * cycles + [1]
    assert 17 * cycles <= reported.count(2) <= 19 * cycles   # 18 ms seen at 1 ms sampling
    slipping = [o for o in outs if o.friction_case in (2, 3)]
    assert max(abs(o.rear_slip) for o in slipping) > 0.1
    assert all(o.rear_friction_force > 0.0 for o in slipping)
    assert all(o.rear_friction_force == 0.0 for o in outs if o.friction_case == 1)


def _trigger_time_single_track(rate: float, t_cmd: float, u: float = 2.0) -> float:
    """When the rear grip force first exceeds drift_trigger_mu x W_r [s]: an oracle apart
    from the plant.

    Hand-written single-track model (Table 1: m, I, l_f, l_r; eqs. 8/9 offset-free, 2 tyres
    per axle, case-1 mu_s = 0.9, mu_f = 1), constant forward speed u [m/s] (the motor
    changes it by < 0.1 % in 3 ms), explicit Euler at 10 us (10x finer than the plant's
    RK4 substep). The rear wheels turn from 0 at ``t_cmd`` at the rate limit ``rate``
    [rad/s] to -0.5 rad. Trigger: |2 U_2(beta_r)| > 0.9 x 4.49 N, reached at
    beta_r = 2.058 deg; kinematically (no body motion) that is 1.80 ms after t_cmd, but the
    rear force yaws the body and moves the rear axle sideways, which lowers the slip angle
    and delays the trigger by ~0.65 ms.
    """
    m, inertia, lf, lr = 1.378, 5.8e-3, 0.075, 0.15
    c1 = (-2.146e-5, 1.824e-3, -5.923e-2, 0.958)
    c2 = (-2.542e-5, 2.183e-3, -7.066e-2, 1.118)

    def tyre(c, beta_deg):
        b = abs(beta_deg)
        return math.copysign(((c[0] * b + c[1]) * b + c[2]) * b * b + c[3] * b, beta_deg)

    dt, vy, w, t = 1e-5, 0.0, 0.0, 0.0
    while t < t_cmd + 0.01:
        delta = -min(rate * max(t - t_cmd, 0.0), 0.5)
        beta_r = math.degrees(math.atan2(vy - lr * w, u) - delta)
        beta_f = math.degrees(math.atan2(vy + lf * w, u))
        f_r, f_f = -2 * 1.0 * tyre(c2, beta_r), -2 * 0.9 * tyre(c1, beta_f)
        if abs(f_r) > 0.9 * W_R:
            return t
        vy += ((f_f + f_r * math.cos(delta)) / m - u * w) * dt
        w += ((lf * f_f - lr * f_r * math.cos(delta)) / inertia) * dt
        t += dt
    raise AssertionError('the oracle never triggered')


def test_rate_limited_trigger_fires_between_millisecond_boundaries():
    plant, _ = _forced_drift({'steer_servo.rate_limit': 20.0})
    t_ns = plant.friction.transitions[0].t_ns
    # the command (rear at -0.5 rad) acts from step 10, t = 10 ms; at 20 rad/s the steering
    # ramps through the trigger's slip angle mid-millisecond
    oracle_ns = _trigger_time_single_track(20.0, 0.010) * 1e9       # 12.45 ms
    assert t_ns % DT_NS == 0                  # the plant decides at its 0.1 ms substep starts
    # within one substep of the oracle: the plant reads the state at a substep's start,
    # with the servo already advanced over that substep
    assert abs(t_ns - oracle_ns) <= DT_NS, (t_ns, oracle_ns)
    assert t_ns % 1_000_000 != 0              # between millisecond boundaries
    # 12.4 ms: the substep start just before the oracle's 12.45 ms (the plant's servo angle
    # leads its state by one substep); pinned so that a change of either shows here
    assert t_ns == 12_400_000


def test_static_friction_model_in_the_plant():
    plant, outs = _forced_drift({'friction.model': 'static'})
    assert all(o.friction_case == 1 for o in outs)
    assert not plant.friction.transitions
