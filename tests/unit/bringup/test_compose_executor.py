"""``ssm_bringup.compose.process_executor``: a process with the plant runs on the plant's
``ros.executor`` (``./scripts/run`` puts the recorder in the plant's process, and the
plant's parameter must still choose), else on the recorder's ``executor``, else events."""
from __future__ import annotations

from types import SimpleNamespace

from ssm_bringup.compose import process_executor


def _node(name: str, **params):
    return SimpleNamespace(get_name=lambda: name, params=SimpleNamespace(**params))


def test_the_plant_chooses_then_the_recorder_then_events():
    plant = _node('vehicle_sim', ros=SimpleNamespace(executor='single_threaded'))
    recorder = _node('recorder', executor='batch')
    assert process_executor([recorder, plant]) == 'single_threaded'
    assert process_executor([recorder, _node('view')]) == 'batch'
    assert process_executor([_node('camera'), _node('controller')]) == 'events'
