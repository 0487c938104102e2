"""End to end, issue 7 "Gaps": every recorded stream of a real lockstep recording is
checkable against its stamp grid, and ``scripts/analyze`` / ``scripts/bag check`` report the
missing messages per topic exactly when some are taken out.

One short real run (1 s of sim time); its bag is copied with chosen messages left out
(rewritten with the project's own BagWriter, so only the holes differ).
"""
from __future__ import annotations

import json
import subprocess
import sys

import pytest
from mcap.reader import make_reader

from graph_runner import run_launcher
from ssm_bag.reader import find_mcap, open_bag
from ssm_bag.writer import BagWriter
from ssm_common.topics import spec_for

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # each test starts the whole graph

# topic -> indices of the messages to leave out (holes of 1, 3 and 2 messages)
HOLES = {'/ssm/vehicle/odom': [100], '/ssm/camera/image_raw': [200, 201, 202],
         '/ssm/mocap/markers': [50, 51]}


@pytest.fixture(scope='module')
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp('gaps') / 'run'
    res = run_launcher(['--scenario', 'low_speed', '--duration', '1.0', '--seed', '2',
                        '--no-analysis', '--out', str(out)], timeout=240)
    assert res.returncode == 0, res.stderr[-3000:]
    return out


def _holed_copy(src_bag, dst_bag):
    b = open_bag(src_bag)
    types = b.topics()
    w = BagWriter(dst_bag, custom_data=b.custom_data)
    recs = {t: w.add_topic(spec_for(t, types[t])) for t in types}
    seen: dict[str, int] = {}
    with find_mcap(src_bag).open('rb') as f:
        for _s, ch, m in make_reader(f).iter_messages(log_time_order=True):
            i = seen[ch.topic] = seen.get(ch.topic, -1) + 1
            if i not in HOLES.get(ch.topic, ()):
                w.write(recs[ch.topic], m.log_time, m.data)
    w.close()


def _analyze(bag, out):
    res = subprocess.run([sys.executable, '-m', 'ssm_analysis.cli', str(bag), '--out', str(out)],
                         capture_output=True, text=True, timeout=180)
    assert res.returncode == 0, res.stderr[-3000:]
    return res.stdout, json.loads((out / 'metrics.json').read_text())['counts']


def test_intact_recording_has_no_gap_on_any_stream(recorded):
    report = json.loads((recorded / 'bag' / 'recording_report.json').read_text())
    assert report['all_ok'], report
    res = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'check', str(recorded / 'bag')],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stdout
    stdout, counts = _analyze(recorded / 'bag', recorded / 'analysis')
    for topic, c in counts.items():
        if c['expected'] is not None:
            assert c['missing_gaps'] == 0 and c['received'] == c['expected'], (topic, c)


def test_holes_are_reported_per_topic_by_analyze_and_check(recorded, tmp_path):
    holed = tmp_path / 'holed' / 'bag'
    _holed_copy(recorded / 'bag', holed)
    stdout, counts = _analyze(holed, tmp_path / 'holed')
    for topic, c in counts.items():
        if c['expected'] is None:
            continue
        want = len(HOLES.get(topic, ()))
        assert c['missing_gaps'] == want and c['expected'] - c['received'] == want, (topic, c)
        assert c['gaps'] == (1 if want else 0), (topic, c)
        line = f'  {topic}: {c["received"]}/{c["expected"]} received, {want} missing in gaps'
        assert line in stdout.splitlines(), (line, stdout)
    res = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'check', str(holed)],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 1, res.stdout
    for topic, idx in HOLES.items():
        assert any(line.startswith(f'BAD {topic}:') and f'missing {len(idx)} in 1 gaps' in line
                   for line in res.stdout.splitlines()), res.stdout
    print(res.stdout)
