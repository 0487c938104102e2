"""End to end, issue 7 "Determinism": two lockstep runs with the same seed give
byte-identical serialized messages on every topic; another seed gives other mocap noise.

Compares, per topic, the sequence of (log time, raw CDR bytes) read straight from the MCAP
files, so any difference in any field of any message (or in order or count) fails.
"""
from __future__ import annotations

import hashlib

import pytest
from mcap.reader import make_reader

from graph_runner import run_launcher
from ssm_bag.reader import find_mcap

pytestmark = pytest.mark.e2e

SIM_S = '1.5'
UNSTAMPED = ('/ssm/controller/state',)


def _record(out, seed: int) -> dict[str, list[tuple[int, bytes]]]:
    res = run_launcher(['--scenario', 'high_speed', '--duration', SIM_S, '--seed', str(seed),
                        '--no-analysis', '--out', str(out)], timeout=240)
    assert res.returncode == 0, res.stderr[-3000:]
    topics: dict[str, list[tuple[int, bytes]]] = {}
    with find_mcap(out / 'bag').open('rb') as f:
        for _schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            topics.setdefault(channel.topic, []).append((message.log_time, bytes(message.data)))
    return topics


@pytest.fixture(scope='module')
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp('determinism')
    return {name: _record(root / name, seed) for name, seed in (('a', 11), ('b', 11), ('c', 12))}


def _digest(seq) -> str:
    h = hashlib.sha256()
    for t, data in seq:
        h.update(t.to_bytes(8, 'little'))
        h.update(data)
    return h.hexdigest()[:16]


def test_same_seed_gives_byte_identical_messages_on_every_topic(runs):
    a, b = runs['a'], runs['b']
    assert set(a) == set(b) and len(a) >= 10, (sorted(a), sorted(b))
    assert len(a['/clock']) == 1500
    differing = {}
    for topic in sorted(a):
        # the bytes of every message; the log times too, except on the unstamped topic
        # (std_msgs/String), which the recorder logs at the newest /clock it has seen on
        # arrival: a property of the recording, not of the message
        stamped = topic not in UNSTAMPED
        x = a[topic] if stamped else [d for _, d in a[topic]]
        y = b[topic] if stamped else [d for _, d in b[topic]]
        if x != y:
            first = next((i for i, (p, q) in enumerate(zip(x, y)) if p != q), min(len(x), len(y)))
            differing[topic] = (len(x), len(y), f'first difference at message {first}')
    assert not differing, differing
    print({t: (len(s), _digest(s)) for t, s in sorted(a.items())})


def test_other_seed_gives_other_mocap_noise_on_the_same_trajectory(runs):
    a, c = runs['a'], runs['c']
    ma, mc = a['/ssm/mocap/markers'], c['/ssm/mocap/markers']
    assert [t for t, _ in ma] == [t for t, _ in mc]  # same sample instants
    differ = sum(x != y for (_, x), (_, y) in zip(ma, mc))
    assert differ > 0.9 * len(ma), f'only {differ} of {len(ma)} marker messages differ'
    assert a['/clock'] == c['/clock']
