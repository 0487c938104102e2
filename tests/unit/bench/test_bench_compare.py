"""scripts/bench --compare: which medians it flags, and as better or worse (hand-made data)."""
from __future__ import annotations

from ssm_bench.bench import compare


def _bench(figs: dict[str, dict[str, float]]) -> dict:
    return {'figures': {sec: {name: {'median': v, 'min': v, 'max': v, 'n': 1} for name, v in f.items()}
                        for sec, f in figs.items()}}


def test_only_moves_beyond_10_percent_are_flagged_with_their_direction():
    old = _bench({'headless': {'rtf': 10.0, 'wall_s': 2.0, 'rtf_cpu': 5.0},
                  'realtime': {'late_frames': 0, 'worst_lag_ms': 4.0, 'camera_rate_hz': 1000.0},
                  'gone': {'x_s': 1.0}})
    new = _bench({'headless': {'rtf': 8.0,            # -20 %, higher is better: worse
                               'wall_s': 1.5,         # -25 %, a time: better
                               'rtf_cpu': 5.4},       # +8 %: within 10 %, not flagged
                  'realtime': {'late_frames': 3,      # from 0: worse
                               'worst_lag_ms': 4.3,   # +7.5 %: not flagged
                               'camera_rate_hz': 1000.0},
                  'new_section': {'y_s': 1.0}})       # nothing to compare with: not flagged
    assert compare(new, old) == [
        'headless.rtf: 10.0 -> 8 (-20 %) (worse)',
        'headless.wall_s: 2 -> 1.5 (-25 %) (better)',
        'realtime.late_frames: 0 -> 3 (from 0) (worse)',
    ]


def test_nothing_moved_gives_no_lines():
    b = _bench({'headless': {'rtf': 10.0, 'wall_s': 2.0}})
    assert compare(b, b) == []
