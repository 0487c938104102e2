"""End to end, issue 7 "Determinism": two lockstep runs with the same seed give
byte-identical serialized messages on every topic; another seed gives other mocap noise;
the one-process graph (``--compose``) records the same bytes as the five processes, and so
does a recorder in a process of its own (``--recorder-process own``, every topic from DDS)
against the default recorder in the plant's process (five topics handed over by the plant).

Compares, per topic, the sequence of (log time, raw CDR bytes) read straight from the MCAP
files, so any difference in any field of any message (or in order or count) fails.
"""
from __future__ import annotations

import hashlib

import pytest
from mcap.reader import make_reader

from graph_runner import run_launcher
from ssm_bag.reader import find_mcap
from ssm_bag.writer import deserialize, typestore

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # each test starts the whole graph

SIM_S = '1.5'
UNSTAMPED = ('/ssm/controller/state',)
#: published as rclpy messages, whose serialiser leaves CDR padding bytes uninitialised: the
#: five processes and --compose gave the same values with other padding (camera_info's and
#: the state string's), so these two are compared after re-serialising (zeros in padding);
#: every other topic is written by the nodes' own CDR writers and compared as recorded
RCLPY_SERIALISED = ('/ssm/camera/camera_info', '/ssm/controller/state')


def _record(out, seed: int, *flags: str) -> dict[str, list[tuple[int, bytes]]]:
    res = run_launcher(['--scenario', 'high_speed', '--duration', SIM_S, '--seed', str(seed),
                        '--no-analysis', '--out', str(out), *flags], timeout=240)
    assert res.returncode == 0, res.stderr[-3000:]
    topics: dict[str, list[tuple[int, bytes]]] = {}
    with find_mcap(out / 'bag').open('rb') as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            data = bytes(message.data)
            if channel.topic in RCLPY_SERIALISED:
                data = _canonical(data, schema.name)
            topics.setdefault(channel.topic, []).append((message.log_time, data))
    return topics


def _canonical(data: bytes, typename: str) -> bytes:
    """The message re-serialised by rosbags, which writes zeros into CDR padding."""
    return bytes(typestore().serialize_cdr(deserialize(data, typename), typename))


@pytest.fixture(scope='module')
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp('determinism')
    runs = {name: _record(root / name, seed) for name, seed in (('a', 11), ('b', 11), ('c', 12))}
    runs['compose'] = _record(root / 'compose', 11, '--compose')
    runs['own'] = _record(root / 'own', 11, '--recorder-process', 'own')
    return runs


def _digest(seq) -> str:
    h = hashlib.sha256()
    for t, data in seq:
        h.update(t.to_bytes(8, 'little'))
        h.update(data)
    return h.hexdigest()[:16]


def _differing(a, b) -> dict:
    differing = {}
    for topic in sorted(set(a) | set(b)):
        stamped = topic not in UNSTAMPED
        x = a.get(topic, []) if stamped else [d for _, d in a.get(topic, [])]
        y = b.get(topic, []) if stamped else [d for _, d in b.get(topic, [])]
        if x != y:
            first = next((i for i, (p, q) in enumerate(zip(x, y)) if p != q), min(len(x), len(y)))
            differing[topic] = (len(x), len(y), f'first difference at message {first}')
    return differing


def test_compose_records_the_same_bytes_as_the_five_processes(runs):
    """--compose (every node in one process, one executor) for the same seed: complete (every
    1 kHz topic 1500 messages, as the process graph) and byte-identical on every topic."""
    a, c = runs['a'], runs['compose']
    assert sorted(c) == sorted(a)
    for topic in ('/clock', '/ssm/vehicle/odom', '/ssm/camera/image_raw', '/ssm/controller/command'):
        assert len(c[topic]) == 1500, (topic, len(c[topic]))
    assert not _differing(a, c), _differing(a, c)


def test_a_recorder_of_its_own_records_the_same_bytes_as_the_one_beside_the_plant(runs):
    """The messages the plant hands over (its outputs, the commands it receives) are the
    bytes DDS delivers: complete and byte-identical on every topic."""
    a, own = runs['a'], runs['own']
    assert sorted(own) == sorted(a)
    for topic in ('/clock', '/ssm/vehicle/tyre_state', '/ssm/controller/command'):
        assert len(a[topic]) == len(own[topic]) == 1500, (topic, len(a[topic]), len(own[topic]))
    assert not _differing(a, own), _differing(a, own)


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
