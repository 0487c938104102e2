"""The three steering mechanisms of issue 15 (and the paper's) on a circle of R = 0.5 m, slowly,
on the headless loop (bit-identical to the graph): the sensor stays on the tape and the axles
run on the radii the circular geometry of docs/PHYSICS.md section 12 predicts.

Oracle (independent of the plant): a rigid no-slip bicycle with wheel angles
``delta_f = k_f phi``, ``delta_r = k_r phi`` turns about the point where the wheel normals
cross, in the body frame at the rear axle Q ``C = (-C_y tan delta_r, C_y)``,
``C_y = L / (tan delta_f - tan delta_r)``; the sensor at the arm's tip, ``P + l (cos phi,
sin phi)`` with the pivot at the (leading) front axle P = (L, 0), is on the tape when
``|S - C| = R``. That one equation in phi gives the steady state of the linear law, and the
axle radii ``|P - C|``, ``|Q - C|``.

Tolerance 2.5 mm on each mean axle radius: at 0.3 m/s the centripetal force
m v^2 / R = 0.25 N needs slip angles of about 0.1 deg, which move the turn centre by
R beta ~ 1 mm (measured: <= 0.8 mm, and 2-3 mm at 0.5 m/s, growing as v^2); the mechanisms
differ by 50-100 mm (rear axle 0.545 m against 0.448 m and 0.500 m), and the exact SSM
relation's 'pivot on the tape' (R_P = 0.500 m) differs from the linear law's by 1.4-3.5 mm, so
the test sees which relation the car follows. The sensor must stay inside the 20 mm tape:
within 2 mm of its centreline.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from ssm_bringup import headless

R, L, ARM = 0.5, 0.225, 0.225
CIRCLE = """description: a full circle of radius 0.5 m (steady cornering)
start: {x: 0.0, y: -0.5, heading: 0.0}
tape_width: 0.02
closed: true
segments:
  - arc: {radius: 0.5, angle: 360.0}
gaps: []
"""


def steady_state(k_front: float, k_rear: float) -> tuple[float, float, float]:
    """(phi [rad], R_P [m], R_Q [m]) of the no-slip bicycle under the linear law (docstring)."""
    def centre(phi: float) -> tuple[float, float]:
        cy = L / (math.tan(k_front * phi) - math.tan(k_rear * phi))
        return -cy * math.tan(k_rear * phi), cy

    def gap(phi: float) -> float:
        cx, cy = centre(phi)
        return math.hypot(L + ARM * math.cos(phi) - cx, ARM * math.sin(phi) - cy) - R

    lo, hi = 1e-3, 1.2
    assert gap(lo) > 0.0 > gap(hi)
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if gap(mid) > 0.0 else (lo, mid)
    phi = 0.5 * (lo + hi)
    cx, cy = centre(phi)
    return phi, math.hypot(L - cx, cy), math.hypot(cx, cy)


def _run(tmp_path, scenario: str, lead: float) -> dict[str, np.ndarray]:
    """6 s on the circle at duty 0.15 (0.3 m/s); the last 3 s (steady) of the axle distances."""
    course = tmp_path / 'circle.yaml'
    course.write_text(CIRCLE)
    params = [f'course.file={course}', f'vehicle_sim.initial.x={-lead}', 'vehicle_sim.initial.y=-0.5',
              'vehicle_sim.motor.drive_duty=0.15', 'vehicle_sim.initial.speed=0.33']
    loop = headless.HeadlessLoop(headless.resolve_params(scenario, duration=6.0, params=params),
                                 keep_odom=False)
    rows = []
    publish = loop._publish

    def record(out):
        rows.append((out.front_x, out.front_y, out.rear_x, out.rear_y, out.theta,
                     out.arm_angle_true, out.front_steer_angle_true, out.steer_angle_true))
        publish(out)

    loop._publish = record
    loop.run()
    a = np.array(rows[3000:])
    sensor = (a[:, 0] + ARM * np.cos(a[:, 4] + a[:, 5]), a[:, 1] + ARM * np.sin(a[:, 4] + a[:, 5]))
    return {'front': np.hypot(a[:, 0], a[:, 1]), 'rear': np.hypot(a[:, 2], a[:, 3]),
            'sensor': np.hypot(*sensor) - R, 'arm': a[:, 5], 'delta_f': a[:, 6], 'delta_r': a[:, 7]}


@pytest.mark.parametrize('scenario, lead, k_front, k_rear', [
    ('low_speed', 0.075, 0.0, -2.0),             # the paper's rear-steer SSM
    ('front_steer', 0.075, 0.6667, 0.0),
    ('four_wheel_reverse', 0.075, 0.5, -0.5),
    ('backing_car', 0.15, 0.0, -2.0),            # travel frame: the leading axle is 'front'
])
def test_axles_run_on_the_predicted_radii_and_the_sensor_on_the_tape(tmp_path, scenario, lead,
                                                                      k_front, k_rear):
    got = _run(tmp_path, scenario, lead)
    phi, r_front, r_rear = steady_state(k_front, k_rear)
    assert np.abs(got['sensor']).max() < 0.002
    assert np.mean(got['front']) == pytest.approx(r_front, abs=0.0025)
    assert np.mean(got['rear']) == pytest.approx(r_rear, abs=0.0025)
    assert np.mean(got['arm']) == pytest.approx(phi, abs=math.radians(0.5))
    assert np.mean(got['delta_f']) == pytest.approx(k_front * np.mean(got['arm']), abs=1e-3)
    assert np.mean(got['delta_r']) == pytest.approx(k_rear * np.mean(got['arm']), abs=1e-3)


def test_the_oracle_reproduces_the_papers_numbers():
    """Rear-steer SSM, eqs. 1-3: the pivot on the tape needs phi = asin(L/2R) = 13.0 deg and
    delta_r = atan(L/R) = 24.2 deg; the law -2 phi steers 2 x 12.19 = 24.38 deg with the pivot
    3.5 mm inside the tape; the reverse-phase 4WS with l = L has no linearisation error."""
    phi, r_front, r_rear = steady_state(0.0, -2.0)
    assert math.degrees(phi) == pytest.approx(12.19, abs=0.01)
    assert (r_front, r_rear) == pytest.approx((0.4965, 0.5451), abs=1e-4)
    phi, r_front, r_rear = steady_state(0.5, -0.5)
    assert phi == pytest.approx(2 * math.asin(L / (2 * R)), abs=1e-9)
    assert (r_front, r_rear) == pytest.approx((R, R), abs=1e-9)
    phi, r_front, r_rear = steady_state(2 / 3, 0.0)
    assert (r_front, r_rear) == pytest.approx((0.5014, 0.4481), abs=1e-4)
