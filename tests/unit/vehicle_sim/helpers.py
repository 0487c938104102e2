"""Small helpers shared by the plant tests: parameter sets and open-loop runs."""
from __future__ import annotations

import math
from typing import Any, Callable, Mapping

from ssm_common.params import replace_flat

from ssm_vehicle_sim.core.params import VehicleSimParams
from ssm_vehicle_sim.core.plant import Command, Plant, PlantOutput

R_CURVE = 0.5      # [m] course radius
WHEELBASE = 0.225  # [m]

IDEAL_SERVOS = {
    'steer_servo.dead_time': 0.0, 'steer_servo.time_constant': 0.0, 'steer_servo.rate_limit': 1e6,
    'arm_servo.time_constant': 0.0, 'arm_servo.rate_limit': 1e6,
}
"""Servos that reach their target within the substep the command arrives."""


def params(changes: Mapping[str, Any] | None = None) -> VehicleSimParams:
    """Defaults with some dotted parameters changed."""
    return replace_flat(VehicleSimParams(), dict(changes or {}))


def on_circle(speed: float, radius: float = R_CURVE, lf: float = 0.075) -> dict[str, float]:
    """Initial state with the front axle on a CCW circle about (0, 0), at the circle's bottom,
    moving at ``speed`` [m/s], rigidly rotating about the centre, rear steer at atan(L/R)."""
    w = speed / radius
    return {'initial.x': -lf, 'initial.y': -radius, 'initial.theta': 0.0,
            'initial.speed': w * radius, 'initial.lateral_speed': -w * lf, 'initial.yaw_rate': w,
            'initial.steer_angle': -math.atan(WHEELBASE / radius)}


def run(plant: Plant, steps: int, command: Callable[[PlantOutput], Command | None] | Command | None,
        record: bool = True) -> list[PlantOutput]:
    """Step ``plant`` ``steps`` times; return the outputs at each step before it (and the last)."""
    outs = []
    for _ in range(steps):
        out = plant.output()
        if record:
            outs.append(out)
        cmd = command(out) if callable(command) else command
        plant.step(cmd)
    outs.append(plant.output())
    return outs
