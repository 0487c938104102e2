"""Plant API: determinism, initial state, outputs, targets, divergence, quaternion."""
from __future__ import annotations

import dataclasses
import math

import pytest

from ssm_vehicle_sim.core.errors import CommandError, SimulationDiverged
from ssm_vehicle_sim.core.plant import Command, Plant, PlantOutput, yaw_to_quaternion
from ssm_vehicle_sim.core.schedule import CommandSchedule

from .helpers import params, run

CONTRACT_FIELDS = ('t_ns x y theta vx vy omega v_forward v_left arm_angle arm_rate steer_angle '
                   'steer_rate front_slip rear_slip front_lateral_force rear_lateral_force '
                   'rear_friction_force drive_force front_axle_speed rear_axle_speed friction_case '
                   'drive_enabled').split()


def wobble(out: PlantOutput) -> Command:
    """A busy, deterministic command sequence that also drifts at 2 m/s."""
    k = out.k
    return Command(0.3 * math.sin(k / 17.0), -0.5 if 100 <= k < 160 else 0.2 * math.sin(k / 23.0),
                   0.0 if k > 450 else 1.0)


def test_two_identical_runs_are_bit_identical():
    """Test 6 (first half)."""
    a = run(Plant(params()), 500, wobble)
    b = run(Plant(params()), 500, wobble)
    assert a == b                                  # dataclass equality: every field, exactly
    assert any(o.friction_case == 2 for o in a)   # the run exercised the drift path
    assert a[-1].drive_enabled == 0


def test_contract_fields_exist_in_order():
    names = [f.name for f in dataclasses.fields(PlantOutput)]
    assert names[:len(CONTRACT_FIELDS)] == CONTRACT_FIELDS
    with pytest.raises(dataclasses.FrozenInstanceError):
        Plant(params()).output().x = 1.0  # type: ignore[misc]


def test_initial_state_table_2():
    plant = Plant(params())
    out = plant.output()
    assert (plant.k, plant.t_ns) == (0, 0)
    assert (out.t_ns, out.x, out.y, out.theta) == (0, -0.5, -0.5, 0.0)
    assert (out.vx, out.vy, out.omega) == (2.0, 0.0, 0.0)
    assert out.front_x == pytest.approx(-0.5 + 0.075) and out.rear_x == pytest.approx(-0.5 - 0.15)
    assert (out.arm_angle, out.steer_angle, out.drive_enabled, out.friction_case) == (0.0, 0.0, 1, 1)


def test_time_advances_one_millisecond_per_step():
    plant = Plant(params())
    for k in range(1, 6):
        plant.step(None)
        assert plant.k == k and plant.t_ns == k * 1_000_000 and plant.output().t_ns == k * 1_000_000


def test_body_velocities_and_axle_speeds_are_consistent():
    plant = Plant(params())
    run(plant, 300, wobble, record=False)
    o = plant.output()
    c, s = math.cos(o.theta), math.sin(o.theta)
    assert o.v_forward == pytest.approx(o.vx * c + o.vy * s)
    assert o.v_left == pytest.approx(-o.vx * s + o.vy * c)
    assert o.front_axle_speed == pytest.approx(math.hypot(o.v_forward, o.v_left + 0.075 * o.omega))
    assert o.rear_axle_speed == pytest.approx(math.hypot(o.v_forward, o.v_left - 0.15 * o.omega))


def test_none_keeps_previous_targets():
    plant = Plant(params())
    plant.step(Command(0.1, -0.2, 0.5))
    for _ in range(500):
        plant.step(None)
    o = plant.output()
    assert (o.arm_target, o.steer_target, o.drive_command) == (0.1, -0.2, 0.5)
    assert o.arm_angle_true == pytest.approx(0.1, abs=1e-9)
    assert o.steer_angle == pytest.approx(-0.2, abs=1e-9)   # 25 lag time constants


def test_step_rejects_non_commands():
    with pytest.raises(CommandError):
        Plant(params()).step((0.0, 0.0, 1.0))  # type: ignore[arg-type]


def test_divergence_is_reported():
    plant = Plant(params({'sim.max_speed': 2.05, 'initial.speed': 2.0}))
    with pytest.raises(SimulationDiverged, match='sim.max_speed'):
        run(plant, 2000, Command(0.0, 0.0, 1.0), record=False)


def test_yaw_to_quaternion():
    for th in (0.0, 0.3, -2.0, math.pi, 7.0):
        x, y, z, w = yaw_to_quaternion(th)
        assert (x, y) == (0.0, 0.0)
        assert z * z + w * w == pytest.approx(1.0)
        yaw = math.atan2(2 * w * z, 1 - 2 * z * z)     # standard yaw of a z-rotation quaternion
        assert math.cos(yaw) == pytest.approx(math.cos(th)) and math.sin(yaw) == pytest.approx(math.sin(th))
    assert yaw_to_quaternion(math.pi / 2) == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)))


def test_lockstep_loop_with_schedule_matches_direct_commands():
    """Commands through a CommandSchedule with d = 1 act one step after their frame."""
    p = params()
    direct, looped = Plant(p), Plant(p)
    sched = CommandSchedule(p.sim.control_latency_steps)
    previous = None
    for k in range(200):
        cmd = wobble(looped.output())
        sched.add(k, cmd)
        assert sched.ready(k) and not sched.ready(k + 2)
        looped.step(sched.command_for_step(k))
        direct.step(previous)
        previous = cmd
        assert looped.output() == direct.output()
