"""ssm_playback's ROS-free parts: topic selection, merged stream, clock ticks, read-ahead, pacing."""
from __future__ import annotations

import threading

import pytest

from bag_synth import Synth, messages_in, write_synth_bag
from ssm_bag import open_bag
from ssm_playback.pacing import Pacer
from ssm_playback.stream import (PlaybackError, ReadAhead, SelectionError, clock_ticks,
                                 messages, parse_remaps, plan_topics)

MS = 1_000_000


@pytest.fixture(scope='module')
def synth_bag(tmp_path_factory):
    d = tmp_path_factory.mktemp('play') / 'bag'
    write_synth_bag(d, Synth(steps=300, drop_odom=()))
    return d


def test_plan_puts_the_clock_first_and_marks_latched_topics(synth_bag):
    b = open_bag(synth_bag)
    topics = plan_topics(b.topics())
    assert topics[0].name == '/clock' and not topics[0].generated
    assert [t.name for t in topics[1:]] == sorted(set(b.topics()) - {'/clock'})
    assert {t.name for t in topics if t.latched} == {'/ssm/controller/state'}


def test_a_generated_clock_replaces_the_recorded_one(synth_bag):
    topics = plan_topics(open_bag(synth_bag).topics(), clock=True)
    assert topics[0].generated and topics[0].msgtype == 'rosgraph_msgs/msg/Clock'
    assert [t.recorded for t in topics].count('/clock') == 1


def test_topics_exclude_and_remap(synth_bag):
    b = open_bag(synth_bag)
    topics = plan_topics(b.topics(), only=['/ssm/vehicle/odom', '/ssm/controller/log'],
                         exclude=['/ssm/controller/log'],
                         remap=parse_remaps(['/ssm/vehicle/odom:=/replay/odom']))
    assert [(t.recorded, t.name) for t in topics] == [('/ssm/vehicle/odom', '/replay/odom')]


@pytest.mark.parametrize('kw, words', [
    ({'only': ['/nope']}, ['--topics', "'/nope'", 'available', '/ssm/vehicle/odom']),
    ({'exclude': ['/nope']}, ['--exclude', "'/nope'"]),
    ({'remap': {'/nope': '/x'}}, ['--remap', "'/nope'"]),
    ({'remap': {'/ssm/vehicle/odom': '/clock'}}, ['several topics on /clock']),
    ({'only': ['/clock'], 'clock': True}, ['no topic left']),
])
def test_bad_selections_name_the_problem(synth_bag, kw, words):
    with pytest.raises(SelectionError) as exc:
        plan_topics(open_bag(synth_bag).topics(), **kw)
    for w in words:
        assert w in str(exc.value)


@pytest.mark.parametrize('text', ['a:=/b', '/a=/b', '/a:=b', '/a'])
def test_malformed_remaps_are_refused(text):
    with pytest.raises(SelectionError, match='FROM:=/TO'):
        parse_remaps([text])


def test_clock_ticks_are_the_multiples_of_the_period_in_the_span():
    assert list(clock_ticks(0, 3 * MS, MS)) == [0, MS, 2 * MS, 3 * MS]
    assert list(clock_ticks(1, 25, 10)) == [10, 20]
    assert list(clock_ticks(5, 4, 10)) == []


def test_merged_stream_is_every_recorded_message_in_time_order(synth_bag):
    b = open_bag(synth_bag)
    topics = plan_topics(b.topics())
    items = list(messages(b, topics, 0, 299 * MS))
    recorded = messages_in(synth_bag)
    for i, t in enumerate(topics):  # per topic: the recorded messages, in recorded order
        assert [(s, d) for s, j, d in items if j == i] == recorded[t.recorded]
    stamps = [(s, j) for s, j, _ in items]
    assert stamps == sorted(stamps)  # by time; at one time in topic order (/clock first)


def test_start_offset_skips_earlier_messages_but_keeps_the_latched_state(synth_bag):
    b = open_bag(synth_bag)
    topics = plan_topics(b.topics())
    items = list(messages(b, topics, 100 * MS, 299 * MS))
    state = next(i for i, t in enumerate(topics) if t.name == '/ssm/controller/state')
    assert items[0][:2] == (100 * MS, 0)  # the clock of the first kept step
    held = [it for it in items if it[1] == state]
    assert [s for s, _, _ in held] == [100 * MS]  # recorded at 0, given at the start
    assert held[0][2] == messages_in(synth_bag)['/ssm/controller/state'][0][1]
    assert min(s for s, _, _ in items) == 100 * MS


def test_generated_clock_ticks_precede_the_messages_of_their_time(synth_bag):
    b = open_bag(synth_bag)
    topics = plan_topics(b.topics(), clock=True)
    items = list(messages(b, topics, 0, 299 * MS, clock_period_ns=10 * MS))
    ticks = [(k, s) for k, (s, i, d) in enumerate(items) if i == 0]
    assert [s for _, s in ticks] == list(range(0, 300 * MS, 10 * MS))
    assert all(items[k][2] is None for k, _ in ticks)
    for k, s in ticks:  # nothing of that time came before its tick
        assert all(it[0] < s for it in items[:k])


def test_read_ahead_gives_the_items_in_order_and_passes_errors_on():
    items = [(k, 0, bytes([k % 256])) for k in range(1000)]
    assert list(ReadAhead(iter(items), depth=10)) == items

    def broken():
        yield from items[:5]
        raise ValueError('damaged chunk')
    got = []
    with pytest.raises(ValueError, match='damaged chunk'):
        for it in ReadAhead(broken(), depth=3):
            got.append(it)
    assert got == items[:5]
    with pytest.raises(PlaybackError, match='at least 1'):
        ReadAhead(iter(items), depth=0)


class FakeClock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_pacer_maps_bag_time_to_wall_time_at_the_rate():
    clock = FakeClock()
    p = Pacer(2.0, now=clock)
    p.anchor(5_000 * MS)
    assert p.delay(5_000 * MS) == 0.0
    assert p.delay(6_000 * MS) == pytest.approx(0.5)  # 1 s of bag at x2
    clock.t += 0.5
    assert p.delay(6_000 * MS) == pytest.approx(0.0)


def test_pause_freezes_bag_time_and_resume_goes_on_where_it_stopped():
    clock = FakeClock()
    p = Pacer(1.0, now=clock)
    p.anchor(0)
    clock.t += 0.3
    p.pause()
    assert p.delay(MS) == float('inf')
    clock.t += 10.0
    p.resume()
    assert p.delay(300 * MS) == pytest.approx(0.0)
    assert p.delay(400 * MS) == pytest.approx(0.1)


def test_lockstep_pacer_never_waits_and_a_stop_ends_a_wait():
    assert Pacer(None).delay(10**15) == 0.0
    p = Pacer(1.0)
    p.anchor(0)
    stop = threading.Event()
    stop.set()
    assert p.wait_until_due(10**12, stop) is False
    with pytest.raises(ValueError):
        Pacer(0.0)
