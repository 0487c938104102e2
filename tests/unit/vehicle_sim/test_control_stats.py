"""Control-loop figures of a realtime run, against hand-counted sequences."""
from __future__ import annotations

from ssm_vehicle_sim.core.control_stats import ControlStats


def test_a_loop_that_keeps_up_answers_every_frame_at_the_latency():
    s = ControlStats()
    for k in range(1000):
        s.record(k, k - 1 if k >= 1 else None)  # d = 1: frame k-1 acts at step k
    out = s.summary(sim_s=1.0)
    assert out == {'command_age_p50_ms': 1.0, 'command_age_p99_ms': 1.0, 'command_age_max_ms': 1.0,
                   'control_rate_hz': 999.0, 'frames_skipped': 0}


def test_a_slow_loop_answers_every_third_frame_and_acts_late():
    # commands for frames 0, 3, 6, ... each arrive 2 ms late and act for 3 steps
    s = ControlStats()
    for k in range(3, 3003):
        j = ((k - 3) // 3) * 3
        s.record(k, j)
    out = s.summary(sim_s=3.0)
    # ages per frame: 3, 4, 5 -> one third of the steps each
    assert (out['command_age_p50_ms'], out['command_age_p99_ms'], out['command_age_max_ms']) == (4.0, 5.0, 5.0)
    assert out['control_rate_hz'] == 333.3  # frames 0, 3, ..., 2997 in 3 s
    assert out['frames_skipped'] == 2 * 999  # frames 1, 2, 4, 5, ..., 2995, 2996
    assert s.percentile(1 / 3) == 3


def test_no_command_yet_gives_no_ages():
    s = ControlStats()
    s.record(0, None)
    assert s.summary(sim_s=0.0) == {'command_age_p50_ms': None, 'command_age_p99_ms': None,
                                    'command_age_max_ms': None, 'control_rate_hz': 0.0,
                                    'frames_skipped': 0}
