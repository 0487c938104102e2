"""The native recorder core against the Python one: the same messages give the same bag.

The oracle is ``RecorderCore`` (whose rules the other tests of this folder pin down): fed
the same serialized messages in the same order, ``NativeRecorderCore`` must write the same
MCAP file byte for byte, the same metadata.yaml and the same report, and hand out the same
progress at the same messages. The message mix covers every branch of the C code: all stamp
sources, both CDR byte orders, undecodable stamps, holes, repeats, stamps behind, off-grid
and negative stamps, the mocap grid, chunks closed by size in two streams, and a topic
outside the contract table.
"""
from __future__ import annotations

import json
import shutil
import struct

import numpy as np
import pytest

from ssm_bag.writer import REPORT_NAME
from ssm_common.params import from_flat
from ssm_common.topics import mocap_stamp
from ssm_recorder.core import RecorderCore, RecorderParams
from ssm_recorder.core.native import NATIVE_MISSING, NativeRecorderCore, native_available

if not native_available():
    if shutil.which('cc') or shutil.which('gcc'):
        pytest.fail(f'a C compiler is here, but {NATIVE_MISSING}', pytrace=False)
    pytest.skip(f'no C compiler on this machine: {NATIVE_MISSING}', allow_module_level=True)

TOPICS = ('/clock', '/ssm/vehicle/odom', '/ssm/camera/image_raw', '/ssm/camera/camera_info',
          '/ssm/controller/command', '/ssm/controller/log', '/ssm/controller/state',
          '/ssm/mocap/markers', '/x/extra:std_msgs/msg/String')


def _stamped(t_ns: int, payload: bytes, big_endian: bool = False) -> bytes:
    sec, nsec = divmod(t_ns, 10**9)
    if big_endian:
        return b'\x00\x00\x00\x00' + struct.pack('>iI', sec, nsec) + payload
    return b'\x00\x01\x00\x00' + struct.pack('<iI', sec, nsec) + payload


def message_mix(steps: int, seed: int) -> list[tuple[str, bytes]]:
    """A lockstep-like sequence with every irregularity the C code has a branch for."""
    rng = np.random.default_rng(seed)
    out: list[tuple[str, bytes]] = []
    frame = bytearray(16384)
    for k in range(steps):
        t = k * 1_000_000
        out.append(('/clock', _stamped(t, b'')))
        if k not in (40, 41, 42):  # a hole in odometry
            out.append(('/ssm/vehicle/odom', _stamped(t, rng.bytes(int(rng.integers(0, 300))),
                                                      big_endian=k % 17 == 0)))
        frame[int(rng.integers(0, len(frame)))] = int(rng.integers(0, 256))
        out.append(('/ssm/camera/image_raw', _stamped(t, bytes(frame))))
        out.append(('/ssm/controller/command', _stamped(t, rng.bytes(40))))
        if k % 10 == 0:
            out.append(('/ssm/controller/log', _stamped(t + (1 if k == 70 else 0), b'log')))
        n_mocap = (t * 240) // 10**9
        if mocap_stamp(n_mocap) >= t - 1_000_000 and mocap_stamp(n_mocap) <= t and k % 4 == 0:
            out.append(('/ssm/mocap/markers', _stamped(mocap_stamp(n_mocap), rng.bytes(64))))
        if k == 5:
            out.append(('/ssm/camera/camera_info', _stamped(0, b'info')))
        if k in (33, 34):
            out.append(('/ssm/controller/state', b'\x00\x01\x00\x00\x05\x00\x00\x00lost\x00'))
        if k == 50:
            out.append(('/ssm/vehicle/odom', _stamped(t - 5_000_000, b'behind')))
            out.append(('/ssm/vehicle/odom', _stamped(t, b'repeat')))
            out.append(('/ssm/controller/command', b'\x00\x01'))  # too short for a stamp
            out.append(('/ssm/controller/command', b'\x02\x01' + bytes(20)))  # not CDR
            out.append(('/x/extra', b'\x00\x01\x00\x00\x02\x00\x00\x00a\x00'))
        if k == 60:
            out.append(('/ssm/mocap/markers', _stamped(t + 123, b'off grid')))
        if k == 61:  # a wall-clock stamp: n * 1e9 overflows 64 bits in the grid check
            out.append(('/ssm/mocap/markers', _stamped(mocap_stamp(408_000_000_000 + 7), b'w')))
            out.append(('/ssm/mocap/markers', _stamped(mocap_stamp(408_000_000_000 + 9), b'w')))
            out.append(("/ssm/controller/log", _stamped(-2_000_000_000, b"negative")))
    return out


def _record(core_cls, tmp_path, name: str, messages, **params):
    p = from_flat(RecorderParams, {'output_dir': str(tmp_path / name / 'bag'), 'topics': TOPICS,
                                   'max_chunk_age': 10.0, 'custom_data': 'l_f=0.075', **params})
    core = core_cls(p, wall_clock=lambda: 0.0) if core_cls is RecorderCore else core_cls(p)
    progress = [(i, t) for i, (topic, data) in enumerate(messages)
                if (t := core.on_message(topic, data)) is not None]
    flushed = core.flush_progress()
    counts = core.counts
    core.close()
    return tmp_path / name / 'bag', progress, flushed, counts


@pytest.mark.parametrize('compression,chunk', [('zstd', 65536), ('none', 1 << 20),
                                               ('lz4', 4096)])
def test_native_core_writes_the_python_cores_bag(tmp_path, compression, chunk):
    messages = message_mix(400, seed=3)
    kw = {'compression': compression, 'max_chunk_bytes': chunk}
    py_bag, py_progress, py_flushed, py_counts = _record(RecorderCore, tmp_path, 'py',
                                                         messages, **kw)
    c_bag, c_progress, c_flushed, c_counts = _record(NativeRecorderCore, tmp_path, 'c',
                                                     messages, **kw)
    assert c_progress == py_progress and len(py_progress) > 10
    assert (c_flushed, c_counts) == (py_flushed, py_counts)
    py_mcap, c_mcap = (b / f'{b.name}_0.mcap' for b in (py_bag, c_bag))
    assert c_mcap.read_bytes() == py_mcap.read_bytes()
    assert (c_bag / 'metadata.yaml').read_text() == (py_bag / 'metadata.yaml').read_text()
    reports = [json.loads((b / REPORT_NAME).read_text()) for b in (py_bag, c_bag)]
    for r in reports:
        del r['wall_s'], r['bag']
    assert reports[1] == reports[0]
    topics = reports[0]['topics']
    assert topics['/ssm/vehicle/odom']['missing'] == 3
    assert topics['/ssm/vehicle/odom']['out_of_order'] == 2
    assert topics['/ssm/controller/command']['stamp_errors'] == 2
    assert topics['/ssm/controller/log']['stamp_errors'] == 1  # the negative stamp
    assert topics['/ssm/mocap/markers']['off_grid'] == 1
    assert topics['/ssm/mocap/markers']['holes_ns'][-1] == [mocap_stamp(408_000_000_007),
                                                           mocap_stamp(408_000_000_009)]
    assert reports[0]['chunks'] > 3


def test_native_sink_and_age_flush(tmp_path):
    """The hand-over callable records like ``on_message``; an old chunk closes on tick."""
    p = from_flat(RecorderParams, {'output_dir': str(tmp_path / 'b'), 'topics': TOPICS,
                                   'max_chunk_age': 0.01})
    core = NativeRecorderCore(p)
    sink = core.sink('/clock')
    for k in range(20):
        assert sink(_stamped(k * 1_000_000, b'')) is None  # progress is published in C
    import time
    time.sleep(0.05)
    core.tick()
    deadline = time.monotonic() + 5
    while core.writer.chunks_flushed == 0 and time.monotonic() < deadline:
        time.sleep(0.01)
    assert core.writer.chunks_flushed == 1 and core.good_bytes > 0
    assert core.counts['/clock'] == 20 and core.consumed_ns() == 19_000_000
    with pytest.raises(IndexError):
        core.native.write(len(TOPICS), b'')
    core.close()
