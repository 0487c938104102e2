"""Test 6 (second half): command latency and lockstep readiness."""
from __future__ import annotations

import math

import pytest

from ssm_vehicle_sim.core.errors import CommandError
from ssm_vehicle_sim.core.schedule import Command, CommandSchedule


def cmd(i: float) -> Command:
    return Command(0.01 * i, -0.02 * i, 1.0)


def test_lockstep_not_ready_without_the_command():
    s = CommandSchedule(1)
    assert s.ready(0)                 # k - d < 0: nothing to wait for
    assert not s.ready(1)             # needs command 0
    s.add(0, cmd(0))
    assert s.ready(1)
    assert not s.ready(2)


@pytest.mark.parametrize('d', [1, 2, 5])
def test_latency_respected(d):
    s = CommandSchedule(d)
    for j in range(20):
        s.add(j, cmd(j))
    for k in range(20 + d):
        got = s.command_for_step(k)
        if k - d < 0:
            assert got is None
        else:
            assert got == cmd(min(k - d, 19))


def test_newest_command_with_j_at_most_k_minus_d():
    s = CommandSchedule(2)
    s.add(3, cmd(3))
    s.add(7, cmd(7))
    assert s.command_for_step(4) is None        # only j <= 2 may act: none
    assert s.command_for_step(5) == cmd(3)
    assert s.command_for_step(8) == cmd(3)      # j = 6 missing: keep the newest older one
    assert s.command_for_step(9) == cmd(7)
    assert s.missing == 2                       # steps 4 and 8 ran without command k - d
    assert len(s) == 1                          # older ones dropped


def test_counters_duplicates_out_of_order_late():
    s = CommandSchedule(1)
    assert s.add(0, cmd(0))
    assert not s.add(0, cmd(9))                 # duplicate: the first wins
    assert s.duplicates == 1
    s.add(2, cmd(2))
    s.add(1, cmd(1))                            # older than the newest: out of order
    assert s.out_of_order == 1
    assert s.command_for_step(1) == cmd(0)
    assert s.command_for_step(5) == cmd(2)      # step 5 uses j = 2 (3, 4 missing)
    s.add(3, cmd(3))                            # its step 4 is past: late, never used
    assert s.late == 1
    assert s.command_for_step(6) == cmd(3)      # ... but newest j <= 5 now: it is used
    assert s.received == 4


def test_rejects_bad_commands_and_indices():
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(CommandError):
            Command(bad, 0.0, 1.0)
        with pytest.raises(CommandError):
            Command(0.0, bad, 1.0)
        with pytest.raises(CommandError):
            Command(0.0, 0.0, bad)
    for drive in (-0.01, 1.01):
        with pytest.raises(CommandError):
            Command(0.0, 0.0, drive)
    with pytest.raises(CommandError):
        Command(True, 0.0, 1.0)
    s = CommandSchedule(1)
    with pytest.raises(CommandError):
        s.add(-1, cmd(0))
    with pytest.raises(CommandError):
        s.add(1.5, cmd(0))  # type: ignore[arg-type]
    with pytest.raises(CommandError):
        s.add(0, (0.0, 0.0, 1.0))  # type: ignore[arg-type]
    with pytest.raises(CommandError):
        CommandSchedule(0)
    s.command_for_step(5)
    with pytest.raises(CommandError):
        s.command_for_step(4)


def test_has_reports_held_commands():
    s = CommandSchedule(1)
    s.add(4, cmd(4))
    assert s.has(4) and not s.has(3)
