"""The plant: vehicle body, tyres, friction cases, motor and servos, stepped 1 ms at a time.

``Plant.step(cmd)`` integrates step ``k`` (``[t_k, t_k + 1 ms]``) in ``sim.substeps`` RK4
substeps of ``sim.physics_step``. In each substep, in this order:

1. the servos move over the substep (steering, rear and front: the target due after its
   dead time), and the angles they reach are held constant over the RK4 step;
2. the friction case is decided from the state at the start of the substep;
3. one RK4 step of the body with those inputs.

``tyre.model = 'physical'`` replaces steps 2-3 by :class:`~ssm_vehicle_sim.core.physical.PhysicalBody`
(load-scaled curves, friction circles, load transfer, relaxation; no friction cases).

The front steering servo stays idle (not stepped, angle exactly 0) until the first non-zero
front target arrives: a car that is never steered at the front gives bit for bit the
results of the paper's car, which has no front servo.

There is no randomness and no dependence on wall time: equal parameters and equal
commands give bit-identical outputs. ``output()`` reports the state at ``t_k`` with the
forces evaluated there under the present inputs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ssm_common import jit
from ssm_vehicle_sim.core import step_kernel
from ssm_vehicle_sim.core.ackermann import AckermannBody
from ssm_vehicle_sim.core.actuators import CameraArm, SteeringServo
from ssm_vehicle_sim.core.body_step import BodyStepper
from ssm_vehicle_sim.core.dynamics import Inputs, State, VehicleDynamics
from ssm_vehicle_sim.core.errors import CommandError, SimulationDiverged
from ssm_vehicle_sim.core.friction import FrictionModel, PaperLimits
from ssm_vehicle_sim.core.params import STEP_NS, VehicleSimParams
from ssm_vehicle_sim.core.physical import PhysicalBody
from ssm_vehicle_sim.core.schedule import Command
from ssm_vehicle_sim.core.step_kernel import NO_DUE

__all__ = ['Command', 'Plant', 'PlantOutput', 'yaw_to_quaternion']


def yaw_to_quaternion(theta: float) -> tuple[float, float, float, float]:
    """Quaternion ``(x, y, z, w)`` of a rotation by ``theta`` [rad] about +z."""
    half = 0.5 * theta
    return 0.0, 0.0, math.sin(half), math.cos(half)


@dataclass(frozen=True)
class PlantOutput:
    """Everything the plant reports at one step (course frame, SI units).

    The first block is the contract of ARCHITECTURE.md; the fields after ``drive_enabled``
    are extras for analysis and tests.
    """

    t_ns: int                    # t_k [ns]
    x: float                     # CG x [m]
    y: float                     # CG y [m]
    theta: float                 # heading [rad], continuous (not wrapped)
    vx: float                    # CG velocity x [m/s]
    vy: float                    # CG velocity y [m/s]
    omega: float                 # yaw rate [rad/s]
    v_forward: float             # CG velocity along a1 [m/s]
    v_left: float                # CG velocity along a2 [m/s]
    arm_angle: float             # encoder-measured arm angle [rad]
    arm_rate: float              # arm angular speed [rad/s] (model value: no rate sensor)
    steer_angle: float           # measured rear steering angle [rad]
    steer_rate: float            # steering angular speed [rad/s] (model value)
    front_slip: float            # beta_f [rad]
    rear_slip: float             # beta_r [rad]
    front_lateral_force: float   # U_f [N]
    rear_lateral_force: float    # U_r [N]
    rear_friction_force: float   # |kinetic friction| of the rear axle [N]
    drive_force: float           # motor (or brake) force along the rear wheels [N]
    front_axle_speed: float      # |v_P| [m/s]
    rear_axle_speed: float       # |v_Q| [m/s]
    friction_case: int           # 1 grip (also the paper's case 4), 2 drift, 3 slip
    drive_enabled: int           # 1 motor on, 0 stopped (brake)
    k: int = 0                   # step index
    front_x: float = 0.0         # front axle P x [m]
    front_y: float = 0.0         # front axle P y [m]
    rear_x: float = 0.0          # rear axle Q x [m]
    rear_y: float = 0.0          # rear axle Q y [m]
    arm_angle_true: float = 0.0  # true arm angle [rad]
    steer_angle_true: float = 0.0  # true rear steering angle [rad]
    arm_target: float = 0.0      # latest arm target commanded [rad]
    steer_target: float = 0.0    # latest steering target commanded (before the dead time) [rad]
    drive_command: float = 0.0   # latest drive command [0..1]
    drift_armed: int = 1         # 1 when the drift trigger may fire (always since issue 14, see friction)
    front_normal_load: float = 0.0     # W_f now [N] (constant in the paper model)
    rear_normal_load: float = 0.0      # W_r now [N]
    front_friction_limit: float = 0.0  # largest lateral force the front axle can deliver now [N]
    rear_friction_limit: float = 0.0   # largest lateral force the rear axle can deliver now [N]
    front_steer_angle: float = 0.0       # measured front steering angle delta_f [rad] (issue 15)
    front_steer_rate: float = 0.0        # front steering angular speed [rad/s] (model value)
    front_steer_angle_true: float = 0.0  # true front steering angle [rad]
    front_steer_target: float = 0.0      # latest front target commanded (before the dead time) [rad]


assert not hasattr(PlantOutput, '__post_init__'), '_new_output would skip __post_init__'


def _new_output(**values: object) -> PlantOutput:
    """``PlantOutput(**values)`` without the frozen ``__init__``'s 34 ``object.__setattr__``
    calls (a third of ``Plant.output``, which runs every step). ``values`` names every field
    (tests/unit/vehicle_sim/test_plant_output.py); the object is the same frozen dataclass."""
    out = object.__new__(PlantOutput)
    out.__dict__.update(values)
    return out


class Plant:
    """The simulated vehicle (see module docstring).

    Args:
        params: validated parameters of the node.
        fused: step the paper model 1 ms per call of ``core.step_kernel`` (compiled); False:
            substep by substep in Python (the same numbers, bit for bit; for tests).
    """

    def __init__(self, params: VehicleSimParams, fused: bool = True) -> None:
        self.params = params
        sim, ini = params.sim, params.initial
        self.substep_ns = sim.physics_step_ns
        self.substeps = sim.substeps
        self.dt = self.substep_ns * 1e-9
        self.dynamics = VehicleDynamics(params)
        self.rear_load = params.vehicle.rear_load
        self.friction = FrictionModel(params.friction, params.vehicle.rear_load)
        c, s = math.cos(ini.theta), math.sin(ini.theta)
        self.state: State = (ini.x, ini.y, ini.theta, ini.speed * c - ini.lateral_speed * s,
                             ini.speed * s + ini.lateral_speed * c, ini.yaw_rate)
        self.physical: PhysicalBody | None = None
        if params.tyre.model == 'physical':
            body_class = AckermannBody if params.tyre.rear_ackermann else PhysicalBody
            self.physical = body_class(params, self.state, ini.steer_angle)
            self.body: BodyStepper | PhysicalBody = self.physical
        else:
            self.body = BodyStepper(self.dynamics, self.friction, self.rear_load)
        # the paper model steps 1 ms per call of compiled code (core.step_kernel)
        self._fused = fused and self.physical is None
        self._kernel = step_kernel.compiled_plant_step
        if self._fused and jit.active():
            step_kernel.warm_up()
        self._transitions = np.zeros((max(self.substeps, 1), 3), dtype=np.int64)
        self._paper_limits = PaperLimits(params, self.friction)
        self.arm = CameraArm(params.arm_servo, self.dt, ini.arm_angle)
        self.steering = SteeringServo(params.steer_servo, self.dt, ini.steer_angle)
        self.front_steering = SteeringServo(params.front_steer_servo, self.dt)
        self.front_active = False   # True from the first non-zero front target on
        self.front_target = 0.0
        self.drive = ini.drive
        self.arm_target = self.arm.servo.target
        self.steer_target = self.steering.servo.target
        self.max_speed = sim.max_speed
        self._k = 0
        self._output: PlantOutput | None = None

    @property
    def k(self) -> int:
        """Index of the current step: the state is at ``t_k``."""
        return self._k

    @property
    def t_ns(self) -> int:
        """Simulated time of the current state, ``k x 1 ms`` [ns]."""
        return self._k * STEP_NS

    def step(self, cmd: Command | None) -> None:
        """Integrate step ``k`` with the targets of ``cmd`` (None keeps the previous ones).

        Raises:
            CommandError: ``cmd`` is not a Command.
            SimulationDiverged: the state became non-finite or faster than ``sim.max_speed``.
        """
        t0 = self.t_ns
        if cmd is not None:
            if not isinstance(cmd, Command):
                raise CommandError(f'Plant.step expects a Command or None, got {type(cmd).__name__}')
            self.arm.command(cmd.arm_target)
            self.steering.command(t0, cmd.steer_target)
            self.arm_target, self.steer_target, self.drive = cmd.arm_target, cmd.steer_target, cmd.drive
            if cmd.front_target != 0.0:
                self.front_active = True
            if self.front_active:
                self.front_steering.command(t0, cmd.front_target)
            self.front_target = cmd.front_target
        state = self._fused_step(t0) if self._fused else None
        if state is None:
            state = self._substep_loop(t0)
        self.state = state
        self._k += 1
        self._output = None
        self._check(state)

    def _substep_loop(self, t0: int) -> State:
        """The state after step ``k``, substep by substep in Python (the physical tyre model,
        ``fused=False``, and the rare step where a dead-time line releases two targets)."""
        arm, steering, substep = self.arm, self.steering, self.body.substep
        drive, dt, substep_ns, state = self.drive, self.dt, self.substep_ns, self.state
        cos, sin = math.cos, math.sin
        if self.front_active:
            front = self.front_steering
            for i in range(self.substeps):
                t = t0 + i * substep_ns
                steering.advance(t)
                front.advance(t)
                arm.advance()
                delta, delta_f = steering.angle, front.angle
                state = substep(state, cos(delta), sin(delta), drive, t, dt, None,
                                cos(delta_f), sin(delta_f))
        else:
            for i in range(self.substeps):
                t = t0 + i * substep_ns
                steering.advance(t)
                arm.advance()
                delta = steering.angle
                # the friction case from the state at t, then the RK4 step of the body under
                # it: bit for bit rk4_step(lambda y: dynamics.derivative(y, self.inputs()),
                # state, dt)
                state = substep(state, cos(delta), sin(delta), drive, t, dt)
        return state

    def _fused_step(self, t0: int) -> State | None:
        """The state after step ``k`` of the paper model, in one call of
        ``step_kernel.plant_step``; None (nothing done) when a dead-time line would release
        two targets within the step."""
        end = t0 + STEP_NS
        rear = self.steering.line.window(t0, end, NO_DUE)
        front = (self.front_steering.line.window(t0, end, NO_DUE) if self.front_active
                 else (0.0, NO_DUE, 0.0))
        if rear is None or front is None:
            return None
        f, body = self.friction, self.body
        rs, fs, arm = self.steering.servo, self.front_steering.servo, self.arm.servo
        drive = self.drive if type(self.drive) is float else float(self.drive)
        (state, rs.angle, rs.rate, rs.target, f_angle, f_rate, f_target, arm.angle, arm.rate,
         case, start, n) = self._kernel(
            self.state, self.substeps, t0, self.substep_ns, self.dt, drive, rs.packed(), *rear,
            self.front_active, fs.packed(), *front, arm.packed(), f.case, f.case_start_ns,
            f.variable, body._trigger_force, f.drift_ns, body._end_of_slip, body._grip_gain,
            body._gains, body._constants, self._transitions)
        last = t0 + (self.substeps - 1) * self.substep_ns
        self.steering.line.value_at(last)        # drop what the kernel consumed
        if self.front_active:
            fs.angle, fs.rate, fs.target = f_angle, f_rate, f_target
            self.front_steering.line.value_at(last)
        for t, _, to_case in self._transitions[:n].tolist():
            f._enter(to_case, t)
        return state

    def _check(self, state: State) -> None:
        x, y, th, vx, vy, w = state
        if not all(map(math.isfinite, state)):
            raise SimulationDiverged(f'state became non-finite at t = {self.t_ns / 1e9:.3f} s: {state}')
        speed = math.hypot(vx, vy)
        if speed > self.max_speed:
            raise SimulationDiverged(f'CG speed {speed:.2f} m/s exceeds sim.max_speed = '
                                     f'{self.max_speed} m/s at t = {self.t_ns / 1e9:.3f} s')

    def inputs(self) -> Inputs:
        """The inputs the body feels now (true steering angles, drive, current friction case)."""
        delta, delta_f = self.steering.angle, self.front_steering.angle
        mu_s, mu_f, mu_k = self.friction.coefficients
        return Inputs(math.cos(delta), math.sin(delta), self.drive, mu_s, mu_f, mu_k * self.rear_load,
                      math.cos(delta_f), math.sin(delta_f))

    def output(self) -> PlantOutput:
        """The state at ``t_k`` and the forces there (cached until the next step)."""
        if self._output is not None:
            return self._output
        x, y, th, vx, vy, w = self.state
        if self.physical is not None:
            delta, delta_f = self.steering.angle, self.front_steering.angle
            e = self.physical.evaluate(self.state, math.cos(delta), math.sin(delta), self.drive,
                                       math.cos(delta_f), math.sin(delta_f))
            (_, _, _, front_slip, rear_slip, front_lateral, rear_lateral, drive_force, rear_friction,
             front_axle_speed, rear_axle_speed, _, front_load, rear_load, front_limit,
             rear_limit) = e[:16]
            case = self.physical.friction_case(e)
        else:
            # the fields of dynamics.Evaluation, as the plain tuple evaluate() wraps
            (_, _, _, front_slip, rear_slip, front_lateral, rear_lateral, drive_force, rear_friction,
             front_axle_speed, rear_axle_speed, _) = self.dynamics._evaluate(self.state, self.inputs())
            case = self.friction.case
            front_load, rear_load, front_limit, rear_limit = self._paper_limits.at(self.friction)
        c, s = math.cos(th), math.sin(th)
        lf, lr = self.dynamics.l_f, self.dynamics.l_r
        arm, steer, front = self.arm, self.steering, self.front_steering
        self._output = _new_output(
            t_ns=self.t_ns, x=x, y=y, theta=th, vx=vx, vy=vy, omega=w,
            v_forward=vx * c + vy * s, v_left=-vx * s + vy * c,
            arm_angle=arm.measured_angle, arm_rate=arm.servo.rate,
            steer_angle=steer.measured_angle, steer_rate=steer.servo.rate,
            front_slip=front_slip, rear_slip=rear_slip,
            front_lateral_force=front_lateral, rear_lateral_force=rear_lateral,
            rear_friction_force=rear_friction, drive_force=drive_force,
            front_axle_speed=front_axle_speed, rear_axle_speed=rear_axle_speed,
            friction_case=case, drive_enabled=1 if self.drive > 0.0 else 0,
            k=self._k, front_x=x + lf * c, front_y=y + lf * s, rear_x=x - lr * c, rear_y=y - lr * s,
            arm_angle_true=arm.angle, steer_angle_true=steer.angle,
            arm_target=self.arm_target, steer_target=self.steer_target, drive_command=self.drive,
            drift_armed=1 if self.friction.armed else 0,
            front_normal_load=front_load, rear_normal_load=rear_load,
            front_friction_limit=front_limit, rear_friction_limit=rear_limit,
            front_steer_angle=front.measured_angle, front_steer_rate=front.servo.rate,
            front_steer_angle_true=front.angle, front_steer_target=self.front_target)
        return self._output
