"""Parameters of the plant node ``vehicle_sim``: one frozen dataclass, grouped by subsystem.

Every field is declared with :func:`ssm_common.params.param` (description, unit, range), so
the same declaration gives the core's validated configuration, the node's ROS parameters
(dotted names such as ``tyre.beta_fit_max``) and the defaults file
``config/vehicle_sim.yaml``. Numbers are Table 1-3 of the paper where it gives them; the
others are chosen and justified in docs/PHYSICS.md.

Angles are in radians except the tyre polynomial's own domain (degrees, eqs. 8/9).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

from ssm_common import facts
from ssm_common.params import ParameterError, flatten, from_flat, param

from ssm_vehicle_sim.core import course_file
from ssm_vehicle_sim.core.actuator_params import (ArmServoParams, FrontSteerServoParams,
                                                   SteerServoParams)
from ssm_vehicle_sim.core.course import Course
from ssm_vehicle_sim.core.errors import CourseError
from ssm_vehicle_sim.core.path_course import PathCourse

STEP_NS = 1_000_000
"""Length of one plant step (one camera frame, one command) [ns]."""

NODE_NAME = 'vehicle_sim'


@dataclass(frozen=True)
class VehicleParams:
    """Rigid body and axle geometry (Table 1)."""

    mass: float = param(1.378, 'vehicle mass m', unit='kg', low=0.01)
    yaw_inertia: float = param(5.8e-3, 'moment of inertia I about the vertical axis through the CG',
                               unit='kg m^2', low=1e-6)
    l_f: float = facts.l_f()
    l_r: float = facts.l_r()
    front_load: float = param(9.02, 'contact force W_f of the front axle (both tyres)', unit='N', low=0.0)
    rear_load: float = param(4.49, 'contact force W_r of the rear axle (both tyres)', unit='N', low=0.01)
    cg_height: float = param(0.05, 'height H of the CG (Table 1; load transfer of tyre.model '
                             'physical, unused by the paper model)', unit='m', low=0.0)
    tread: float = param(0.134, 'tread width b (Table 1; lateral load transfer of tyre.model '
                         'physical, unused by the paper model)', unit='m', low=0.001)
    tyre_radius: float = param(0.0295, 'tyre radius r_tire', unit='m', low=1e-3)
    rolling_resistance: float = param(0.0, 'rolling resistance coefficient of every tyre (force = '
                                      'coefficient x axle load against the rolling direction); '
                                      'the paper has none while the tyres grip', low=0.0, high=1.0)

    @property
    def wheelbase(self) -> float:
        """L = l_f + l_r [m]."""
        return self.l_f + self.l_r


@dataclass(frozen=True)
class TyreParams:
    """Lateral force curves of eqs. (8)/(9): beta in degrees, force in newtons per tyre; which
    tyre model uses them (docs/PHYSICS.md, sections 3, 4 and 10)."""

    model: str = param('paper', 'paper: eqs. (8)/(9) as applied by eqs. (13)/(14) with the friction '
                       'cases of Table 3 (friction.*); physical: the curves scaled by the actual '
                       'normal load, friction circle per axle, load transfer, tyre relaxation',
                       choices=('paper', 'physical'))

    front_coefficients: tuple[float, ...] = param(
        (-2.146e-5, 1.824e-3, -5.923e-2, 0.958, 8.391e-2),
        'eq. (8) U_1(beta), used by the front tyres: coefficients of beta^4 .. beta^0', unit='N')
    rear_coefficients: tuple[float, ...] = param(
        (-2.542e-5, 2.183e-3, -7.066e-2, 1.118, 5.146e-2),
        'eq. (9) U_2(beta), used by the rear tyres: coefficients of beta^4 .. beta^0', unit='N')
    beta_fit_max: float = param(30.0, 'largest slip angle of the fitted range; the force is held at '
                                'its value there for larger slip angles', unit='deg', low=1.0, high=89.0)
    tyres_per_axle: int = param(2, 'tyres on each axle (eqs. 13/14 apply twice the tyre force)',
                                low=1, high=4)
    slip_speed_epsilon: float = param(0.05, 'floor of |longitudinal axle speed| in the slip angle '
                                      'atan2(v_lat, max(|v_long|, epsilon)); keeps a stopped car regular',
                                      unit='m/s', low=1e-4, high=1.0)
    front_measuring_load: float = param(3.63, 'tyre.model physical: contact force of one tyre at '
                                        'which the front curve (eq. 8) was measured', unit='N',
                                        low=0.01)
    rear_measuring_load: float = param(4.12, 'tyre.model physical: contact force of one tyre at '
                                       'which the rear curve (eq. 9) was measured', unit='N',
                                       low=0.01)
    relaxation_length: float = param(0.03, 'tyre.model physical: relaxation length sigma; the '
                                     'lateral force follows its steady value with time constant '
                                     'sigma / |v_long| (about the tyre radius)', unit='m',
                                     low=1e-3, high=1.0)
    rear_ackermann: bool = param(False, 'tyre.model physical: steer each rear wheel to its own '
                                 'Ackermann angle tan(d_i) = tan(d_r) / (1 + y_i tan(d_r) / L), '
                                 'y_i = +-tread/2, with its own slip angle, load and friction '
                                 'circle; false: both wheels at the bicycle angle d_r')


@dataclass(frozen=True)
class FrictionParams:
    """Variable kinetic friction model of the rear tyres (Table 3, Section III-B); used by
    ``tyre.model = 'paper'`` only."""

    model: str = param('variable', 'variable: cases 1-2-3 of Table 3; static: case 1 forever',
                       choices=('variable', 'static'))
    case1_mu_s: float = param(0.9, 'case 1 (grip): front cornering compensation mu_s', low=0.0)
    case1_mu_f: float = param(1.0, 'case 1 (grip): rear cornering compensation mu_f', low=0.0)
    case1_mu_k: float = param(0.0, 'case 1 (grip): rear kinetic friction coefficient mu_k', low=0.0)
    case2_mu_s: float = param(0.72, 'case 2 (drift): front cornering compensation mu_s', low=0.0)
    case2_mu_f: float = param(0.01, 'case 2 (drift): rear cornering compensation mu_f', low=0.0)
    case2_mu_k: float = param(0.01, 'case 2 (drift): rear kinetic friction coefficient mu_k', low=0.0)
    case3_mu_s: float = param(0.72, 'case 3 (slip): front cornering compensation mu_s', low=0.0)
    case3_mu_f: float = param(0.54, 'case 3 (slip): rear cornering compensation mu_f', low=0.0)
    case3_mu_k: float = param(0.81, 'case 3 (slip): rear kinetic friction coefficient mu_k', low=0.0)
    drift_duration: float = param(0.018, 'T_d: how long case 2 lasts before case 3 begins', unit='s',
                                  low=0.0, high=10.0)
    drift_trigger_mu: float = param(0.9, 'case 1 -> 2 when the rear cornering force of the grip '
                                    'model exceeds drift_trigger_mu x W_r (the rear Coulomb limit)',
                                    low=0.01, high=10.0)
    end_of_slip_angle: float = param(0.1, 'case 3 ends (back to grip) when |rear slip angle| is '
                                     'below this and the grip demand within the drift trigger', unit='rad', low=0.0, high=1.5)
    speed_epsilon: float = param(0.01, 'regularisation speed of the kinetic friction direction '
                                 'v_Q / sqrt(|v_Q|^2 + epsilon^2)', unit='m/s', low=1e-5, high=1.0)


@dataclass(frozen=True)
class MotorParams:
    """DC drive motor of the rear axle, eq. (12) corrected (NOTES.md), and the stop brake."""

    no_load_speed: float = param(3255.0, 'N_f: motor no-load speed at full duty (gives 2.2 m/s)',
                                 unit='rpm', low=1.0)
    stall_torque: float = param(0.025, 'T_m: motor stall torque at full duty', unit='N m', low=0.0)
    gear_ratio: float = param(4.57, 'n_d: reduction from motor to rear wheels', low=0.01)
    drive_duty: float = param(1.0, 'PWM duty of the drive at command 1 (the run\'s speed setting)',
                              low=0.0, high=1.0)
    brake_mu: float = param(0.5, 'brake at drive command 0: Coulomb force brake_mu x W_r against the '
                            'rear axle\'s rolling direction', low=0.0, high=2.0)
    brake_speed_epsilon: float = param(0.02, 'regularisation speed of the brake force direction',
                                       unit='m/s', low=1e-4, high=1.0)


@dataclass(frozen=True)
class SimParams:
    """Time stepping and lockstep of the plant."""

    clock_mode: str = param('lockstep', 'lockstep: a step waits for its command and the followers; '
                            'realtime: paced by the wall clock', choices=('lockstep', 'realtime'))
    physics_step: float = param(1e-4, 'RK4 substep; must divide 1 ms exactly', unit='s',
                                low=1e-6, high=1e-3)
    control_latency_steps: int = param(1, 'd: a command answering frame j acts from step j + d',
                                       low=1, high=100)
    lockstep_timeout: float = param(10.0, 'longest wall-clock wait for a command or a follower',
                                    unit='s', low=0.1, high=3600.0)
    follower_window_steps: int = param(25, 'how many steps followers may lag behind the plant (a '
                                       'short window keeps queues short: measured faster than 200)',
                                       low=1, high=999)
    duration: float = param(0.0, 'simulated time of a run (0: until stopped)', unit='s', low=0.0)
    laps: int = param(0, 'end the run once the front axle has completed this many laps (0: no lap '
                      'limit)', low=0, high=100000)
    realtime_factor: float = param(1.0, 'realtime mode: simulated seconds per wall second',
                                   low=0.01, high=100.0)
    max_speed: float = param(20.0, 'the run fails as diverged above this CG speed', unit='m/s',
                             low=0.1)

    @property
    def physics_step_ns(self) -> int:
        """The RK4 substep in integer nanoseconds [ns]."""
        return int(round(self.physics_step * 1e9))

    @property
    def substeps(self) -> int:
        """RK4 substeps per 1 ms plant step."""
        return STEP_NS // self.physics_step_ns


@dataclass(frozen=True)
class RosParams:
    """Graph wiring of the node (not physics): whom to wait for at start and to follow."""

    wait_for_nodes: tuple[str, ...] = param(('camera', 'controller', 'mocap'),
                                            'nodes that must be present before sim time starts')
    start_timeout: float = param(60.0, 'longest wall-clock wait for wait_for_nodes; then the node '
                                 'fails naming the nodes it has not seen', unit='s', low=1.0,
                                 high=3600.0)
    followers: tuple[str, ...] = param(('/ssm/mocap/progress',),
                                       'progress topics of followers the plant may not outrun')
    executor: str = param('events', 'rclpy executor of the node', choices=('events', 'single_threaded'))


@dataclass(frozen=True)
class InitialParams:
    """Initial state (Table 2): CG position, heading, velocities, actuator angles."""

    x: float = param(-0.5, 'CG x in the course frame', unit='m')
    y: float = param(-0.5, 'CG y in the course frame', unit='m')
    theta: float = param(0.0, 'heading (CCW from +x)', unit='rad')
    speed: float = param(2.0, 'CG velocity along the body axis a1', unit='m/s', low=-20.0, high=20.0)
    lateral_speed: float = param(0.0, 'CG velocity along the body axis a2 (left)', unit='m/s',
                                 low=-20.0, high=20.0)
    yaw_rate: float = param(0.0, 'yaw rate (CCW positive)', unit='rad/s', low=-100.0, high=100.0)
    arm_angle: float = param(0.0, 'camera arm angle, also its target until the first command',
                             unit='rad', low=-3.1, high=3.1)
    steer_angle: float = param(0.0, 'rear steering angle, also its target until the first command',
                               unit='rad', low=-1.5, high=1.5)
    drive: float = param(1.0, 'drive command until the first command', low=0.0, high=1.0)


@dataclass(frozen=True)
class CourseParams:
    """The taped course: the paper's oval (``core.course``) or a course file (``core.course_file``)."""

    file: str = param('', 'course file: a bundled name (oval, s_bend, tight_curve, bay, ellipse) or a path to '
                      'a YAML of segments or of a polyline CSV (see docs/COURSES.md); empty: the '
                      'oval of the course.* parameters below', shared=True)
    straight_length: float = param(0.7, 'length of each straight', unit='m', low=0.0, shared=True)
    radius: float = param(0.5, 'radius of the semicircles\' centreline', unit='m', low=0.01, shared=True)
    start_x: float = param(-0.5, 'x of the start point A (left end of the bottom straight)', unit='m', shared=True)
    start_y: float = param(-0.5, 'y of the start point A', unit='m', shared=True)
    tape_width: float = param(0.02, 'width of the white tape', unit='m', low=1e-4, shared=True)
    tape_gaps: tuple[float, ...] = param((), 'covered stretches of tape as progress pairs '
                                         '[s0_start, s0_end, s1_start, s1_end, ...]; the camera '
                                         'accepts changes while it runs (cover / uncover the tape); '
                                         'with course.file they add to the file\'s gaps',
                                         unit='m', dynamic=True, shared=True)

    def __post_init__(self) -> None:
        self.check()

    def check(self) -> None:
        """Gaps in pairs, ordered, non-overlapping, inside one lap; with a file, none of the
        oval's parameters set (the file gives the geometry). Raises ParameterError."""
        gaps = self.tape_gaps
        if len(gaps) % 2:
            raise ParameterError(f'course.tape_gaps: needs an even number of values (start, end pairs), '
                                 f'got {len(gaps)}')
        pairs = self.gap_pairs()
        for (a0, b0), (a1, _) in zip(pairs, pairs[1:]):
            if a1 < b0:
                raise ParameterError(f'course.tape_gaps: gap ({a1}, ...) starts before the previous gap '
                                     f'(..., {b0}) ends; list gaps in increasing, non-overlapping order')
        if self.file:
            for name in _OVAL_FIELDS:
                if getattr(self, name) != _OVAL_DEFAULTS[name]:
                    raise ParameterError(f'course.{name}: has no effect with course.file '
                                         f'({self.file}), which gives the whole geometry; set one '
                                         f'of the two')
        try:
            self.build()
        except CourseError as exc:
            text = str(exc)
            raise ParameterError(text if text.startswith('course.') else f'course.file: {text}'
                                 if self.file else f'course: {text}') from None

    def gap_pairs(self) -> tuple[tuple[float, float], ...]:
        """``tape_gaps`` as ``((start, end), ...)`` [m]."""
        g = self.tape_gaps
        return tuple((g[i], g[i + 1]) for i in range(0, len(g) - 1, 2))

    def build(self) -> Course | PathCourse:
        """The course these parameters describe (raises CourseError)."""
        if not self.file:
            return Course(self.straight_length, self.radius, self.start_x, self.start_y,
                          self.tape_width, self.gap_pairs())
        course = course_file.load(self.file)
        if not self.tape_gaps:
            return course
        return dataclasses.replace(course, gaps=tuple(sorted(course.gaps + self.gap_pairs())))


_OVAL_FIELDS = ('straight_length', 'radius', 'start_x', 'start_y', 'tape_width')
_OVAL_DEFAULTS = {f.name: f.default for f in dataclasses.fields(CourseParams)}


@dataclass(frozen=True)
class VehicleSimParams:
    """Every parameter of the ``vehicle_sim`` node."""

    vehicle: VehicleParams = field(default_factory=VehicleParams)
    tyre: TyreParams = field(default_factory=TyreParams)
    friction: FrictionParams = field(default_factory=FrictionParams)
    motor: MotorParams = field(default_factory=MotorParams)
    arm_servo: ArmServoParams = field(default_factory=ArmServoParams)
    steer_servo: SteerServoParams = field(default_factory=SteerServoParams)
    front_steer_servo: FrontSteerServoParams = field(default_factory=FrontSteerServoParams)
    sim: SimParams = field(default_factory=SimParams)
    ros: RosParams = field(default_factory=RosParams)
    initial: InitialParams = field(default_factory=InitialParams)
    course: CourseParams = field(default_factory=CourseParams)

    def __post_init__(self) -> None:
        self.check()

    def check(self) -> None:
        """Cross-field rules; raises ParameterError naming the parameter."""
        step = self.sim.physics_step * 1e9
        step_ns = self.sim.physics_step_ns
        if step_ns <= 0 or abs(step - step_ns) > 1e-6 or STEP_NS % step_ns:
            divisors = '1e-4, 5e-5, 2.5e-5, 2e-4, 2.5e-4, 5e-4, 1e-3'
            raise ParameterError(f'sim.physics_step: {self.sim.physics_step!r} s does not divide 1 ms '
                                 f'into a whole number of integer-nanosecond substeps (e.g. {divisors})')
        for name in ('front_coefficients', 'rear_coefficients'):
            coeffs = getattr(self.tyre, name)
            if len(coeffs) != 5:
                raise ParameterError(f'tyre.{name}: expected 5 coefficients (beta^4 .. beta^0), '
                                     f'got {len(coeffs)}')
        if self.sim.laps and not self.course.build().closed:
            raise ParameterError(f'sim.laps: {self.sim.laps} laps requested on an open course '
                                 f'({self.course.file} has two ends); end the run with sim.duration '
                                 f'(--duration) instead')

    # --- derived quantities -----------------------------------------------------------
    def top_speed(self, duty: float | None = None) -> float:
        """Rear-axle speed where the motor's force vanishes at ``duty`` (default
        ``motor.drive_duty``) [m/s]: duty x N_f x 2 pi r_tire / (60 n_d)."""
        d = self.motor.drive_duty if duty is None else duty
        m = self.motor
        return d * m.no_load_speed * 2.0 * math.pi * self.vehicle.tyre_radius / (60.0 * m.gear_ratio)


# --- parameter files ------------------------------------------------------------------
def flatten_ros_yaml(section: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    """Dotted names of a ``ros__parameters`` mapping (nested maps and dotted keys both allowed)."""
    out: dict[str, Any] = {}
    for key, value in section.items():
        name = prefix + str(key)
        if isinstance(value, Mapping):
            out.update(flatten_ros_yaml(value, name + '.'))
        else:
            out[name] = tuple(value) if isinstance(value, list) else value
    return out


def yaml_values(path: str | Path, node: str = NODE_NAME) -> dict[str, Any]:
    """Flat parameter values for ``node`` in one ROS parameter file (``/**`` first, then the
    node's own section), without validation."""
    import yaml  # PyYAML; only needed when reading files

    text = Path(path).read_text()
    root = yaml.safe_load(text) or {}
    out: dict[str, Any] = {}
    for section in ('/**', node, '/' + node):
        body = root.get(section)
        if body is None:
            continue
        if not isinstance(body, Mapping) or 'ros__parameters' not in body:
            raise ParameterError(f'{path}: section {section!r} must hold ros__parameters')
        out.update(flatten_ros_yaml(body['ros__parameters'] or {}))
    return out


def load_params(paths: Iterable[str | Path], overrides: Mapping[str, Any] | None = None,
                node: str = NODE_NAME) -> VehicleSimParams:
    """VehicleSimParams from parameter files applied in order, then ``overrides``.

    A headless run uses this exactly as the node uses ``--params-file``: later files win.
    Integers given for float parameters are accepted. Raises ParameterError.
    """
    values = flatten(VehicleSimParams())
    for path in paths:
        values.update(yaml_values(path, node))
    if overrides:
        values.update(overrides)
    return from_flat(VehicleSimParams, _coerce_numbers(values))


def _coerce_numbers(values: dict[str, Any]) -> dict[str, Any]:
    """YAML writes 2 for 2.0: turn ints into floats where the default is a float."""
    defaults = flatten(VehicleSimParams())
    out = dict(values)
    for name, value in values.items():
        ref = defaults.get(name)
        if isinstance(ref, float) and isinstance(value, int) and not isinstance(value, bool):
            out[name] = float(value)
        elif isinstance(ref, tuple) and isinstance(value, tuple):
            out[name] = tuple(float(v) if isinstance(v, int) and not isinstance(v, bool)
                              and (not ref or isinstance(ref[0], float)) else v for v in value)
    return out
