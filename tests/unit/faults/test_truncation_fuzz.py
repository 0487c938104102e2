"""Issue 7 "Truncation", beyond tests/unit/test_truncation.py: compressed bags cut at
any offset, bags with bytes overwritten anywhere, and repeated repair. Every case is either
refused with a named ``BagError`` naming the repair command, or repaired with a report whose
recovered messages are exactly a prefix of what was written (an in-order subsequence when a
damaged stretch was skipped); nothing else is raised.
"""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / 'support'))
from bag_synth import Synth, messages_in, write_synth_bag  # noqa: E402

import ssm_bag as bag  # noqa: E402
from ssm_bag.errors import BagError, RepairError  # noqa: E402
from ssm_bag.repair import repair  # noqa: E402

pytestmark = pytest.mark.slow  # ~100 s in all on a loaded 2-core machine (4 x 40 damaged bags)

FUZZ = settings(max_examples=40, deadline=None, derandomize=True,  # reproducible in CI
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


@pytest.fixture(scope='module', params=['none', 'zstd'])
def source(request, tmp_path_factory):
    d = tmp_path_factory.mktemp(f'src_{request.param}') / 'bag'
    write_synth_bag(d, Synth(steps=400, drop_odom=()), max_chunk_bytes=8192,
                    compression=request.param)
    return d, messages_in(d), (d / 'bag_0.mcap').read_bytes()


def _damaged(tmp: Path, data: bytes, src: Path, keep_metadata: bool) -> Path:
    if tmp.exists():
        shutil.rmtree(tmp)
    d = tmp / 'bag'
    d.mkdir(parents=True)
    (d / 'bag_0.mcap').write_bytes(data)
    if keep_metadata:
        shutil.copy(src / 'metadata.yaml', d / 'metadata.yaml')
    return d


def _in_order_subsequence(got: list, original: list) -> bool:
    it = iter(original)
    return all(any(m == o for o in it) for m in got)


def _check_outcome(d: Path, original: dict) -> str:
    try:
        bag.open_bag(d)
        opened = True
    except BagError as exc:
        # every refusal of a damaged bag, whichever subclass, names the command that fixes it
        assert type(exc) is not BagError, f'a bare BagError, not a specific subclass: {exc}'
        assert 'scripts/bag repair' in str(exc), (type(exc).__name__, str(exc))
        opened = False
    try:
        report = repair(d)
    except RepairError:
        return 'refused'
    if not report.rewritten:
        assert opened
        return 'intact'
    b = bag.open_bag(d)  # a repaired bag opens
    got = messages_in(d) if sum(b.counts().values()) else {}
    for topic, msgs in got.items():
        if report.skipped_bytes:  # a stretch skipped: what is recovered is exact, in order
            assert _in_order_subsequence(msgs, original[topic]), topic
        else:
            assert msgs == original[topic][:len(msgs)], topic  # an exact prefix, per topic
        assert report.topics[topic].count == len(msgs)
    assert report.recovered_bytes + report.skipped_bytes + report.lost_tail_bytes == \
        report.original_bytes
    assert not repair(d).rewritten  # a second repair finds nothing to do
    return 'repaired'


@FUZZ
@given(frac=st.floats(min_value=0.0, max_value=1.0), keep=st.booleans())
def test_cut_anywhere_is_refused_or_repaired(source, tmp_path, frac, keep):
    src, original, data = source
    n = int(frac * (len(data) - 1))
    assert _check_outcome(_damaged(tmp_path / 'cut', data[:n], src, keep), original) in (
        'refused', 'repaired')


@FUZZ
@given(frac=st.floats(min_value=0.0, max_value=1.0), junk=st.binary(min_size=1, max_size=64))
def test_overwritten_bytes_are_refused_repaired_or_harmless(source, tmp_path, frac, junk):
    src, original, data = source
    at = int(frac * (len(data) - 1))
    damaged = data[:at] + junk + data[at + len(junk):]
    damaged = damaged[:len(data)]
    d = _damaged(tmp_path / 'flip', damaged, src, True)
    outcome = _check_outcome(d, original)
    if outcome == 'intact':
        # repair said "nothing to repair": then every message must read (a refusal that
        # names the repair command while repair has nothing to do would be a dead end)
        b = bag.open_bag(d)
        assert b.verify() == sum(b.counts().values())
        for topic in b.topics():
            for _ in b.read_raw(topic):
                pass
