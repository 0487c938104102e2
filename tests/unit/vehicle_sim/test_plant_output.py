"""Plant.output builds its frozen PlantOutput without __init__: still a complete, equal one."""
from __future__ import annotations

import dataclasses

import pytest

from ssm_vehicle_sim.core.plant import Command, Plant, PlantOutput

from .helpers import params


def test_output_is_a_complete_frozen_plant_output_equal_to_the_constructed_one():
    plant = Plant(params())
    plant.step(Command(0.2, -0.1, 1.0))
    out = plant.output()
    assert type(out) is PlantOutput
    assert set(vars(out)) == {f.name for f in dataclasses.fields(PlantOutput)}
    built = PlantOutput(**dataclasses.asdict(out))
    assert built == out and hash(built) == hash(out) and repr(built) == repr(out)
    with pytest.raises(dataclasses.FrozenInstanceError):
        out.x = 1.0  # type: ignore[misc]
    assert dataclasses.replace(out, k=7).k == 7
