"""End to end, issue 15: the oval given as a course file records the built-in oval's bag, and
a run on a course file is analysed on that course."""
from __future__ import annotations

import json

import pytest
from mcap.reader import make_reader

from graph_runner import run_launcher
from ssm_bag.reader import find_mcap

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # starts the whole graph or a recorded run

UNSTAMPED = ('/ssm/controller/state',)  # logged at arrival: a property of the recording


def _messages(out) -> dict[str, list]:
    topics: dict[str, list] = {}
    with find_mcap(out / 'bag').open('rb') as f:
        for _s, channel, message in make_reader(f).iter_messages(log_time_order=False):
            item = bytes(message.data) if channel.topic in UNSTAMPED else (
                message.log_time, bytes(message.data))
            topics.setdefault(channel.topic, []).append(item)
    return topics


def test_the_oval_as_a_file_gives_the_built_in_ovals_bag(tmp_path):
    runs = {}
    for name, extra in (('built_in', []), ('file', ['--param', 'course.file=oval'])):
        out = tmp_path / name
        res = run_launcher(['--duration', '1.0', '--seed', '3', '--no-analysis', '--out', str(out)]
                           + extra, timeout=240)
        assert res.returncode == 0, res.stderr[-3000:]
        runs[name] = out
    a, b = _messages(runs['built_in']), _messages(runs['file'])
    assert len(a['/clock']) == 1000 and set(a) == set(b)
    assert {t: len(v) for t, v in a.items()} == {t: len(v) for t, v in b.items()}
    assert [t for t in sorted(a) if a[t] != b[t]] == []
    assert (runs['built_in'] / 'bag' / 'metadata.yaml').read_bytes() == \
        (runs['file'] / 'bag' / 'metadata.yaml').read_bytes()


def test_a_file_course_run_is_analysed_on_its_course(tmp_path):
    out = tmp_path / 'ellipse'
    res = run_launcher(['--scenario', 'ellipse', '--duration', '1.5', '--out', str(out)], timeout=240)
    assert res.returncode == 0, res.stderr[-3000:]
    m = json.loads((out / 'metrics.json').read_text())
    assert m['course']['file'].endswith('ellipse.yaml') and m['course']['closed'] is True
    assert m['lap_length_m'] == pytest.approx(4.7596, abs=1e-3)
    # on the tape all the way (front axle within 20 mm of the ellipse's centreline)
    assert m['overall']['front_max'] < 0.02
    assert (out / 'figures' / 'fig4_ground_truth.png').stat().st_size > 10_000
