"""``./scripts/run --foxglove PORT``: a WebSocket client sees every channel and decodes them.

Both ways the launcher hosts the view: beside the recorder (in the plant's process), forwarding what the
recorder takes (a recording run), and as a process of its own (``--no-record``).

The client speaks the Foxglove WebSocket protocol with the ``websockets`` package: it reads
the advertised channels, subscribes to all of them, and decodes the CDR payload of at least
one message per channel with the advertised schema name (rosbags' Jazzy typestore).
"""
from __future__ import annotations

import json
import socket
import struct
import time

import pytest
from websockets.exceptions import InvalidHandshake, InvalidURI
from websockets.sync.client import connect

from graph_runner import ensure_stopped, start_launcher, stop
from ssm_bag.writer import deserialize
from ssm_view.core.params import ViewParams

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # records or plays a run of the whole graph

SUBPROTOCOLS = ['foxglove.sdk.v1', 'foxglove.websocket.v1']


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def _connect(port: int, timeout: float):
    deadline = time.monotonic() + timeout
    while True:
        try:
            return connect(f'ws://127.0.0.1:{port}', subprotocols=SUBPROTOCOLS,
                           max_size=None, open_timeout=5)
        except (OSError, InvalidHandshake, InvalidURI, TimeoutError):
            if time.monotonic() > deadline:
                raise
            time.sleep(0.2)


VIEW_TOPICS = ViewParams().topics  # what --foxglove serves: the layout's topics


@pytest.mark.parametrize('record', [True, False], ids=['in-recorder', 'own-process'])
def test_live_view_advertises_and_forwards_every_topic(tmp_path, record):
    port = _free_port()
    proc = start_launcher(['--foxglove', str(port), '--duration', '6', '--no-analysis',
                           '--out', str(tmp_path / 'run')] + ([] if record else ['--no-record']))
    try:
        ws = _connect(port, timeout=120)
        channels: dict[int, dict] = {}
        decoded: dict[str, object] = {}
        with ws:
            deadline = time.monotonic() + 120
            while len(channels) < len(VIEW_TOPICS) and time.monotonic() < deadline:
                msg = ws.recv(timeout=30)
                if isinstance(msg, str):
                    doc = json.loads(msg)
                    if doc.get('op') == 'advertise':
                        channels.update({c['id']: c for c in doc['channels']})
            assert sorted(c['topic'] for c in channels.values()) == sorted(VIEW_TOPICS)
            assert {c['encoding'] for c in channels.values()} == {'cdr'}
            subs = {k: cid for k, cid in enumerate(channels)}
            ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                {'id': k, 'channelId': cid} for k, cid in subs.items()]}))
            while len(decoded) < len(channels) and time.monotonic() < deadline:
                msg = ws.recv(timeout=30)
                if isinstance(msg, bytes) and msg[0] == 0x01:
                    sub_id, log_time = struct.unpack_from('<IQ', msg, 1)
                    ch = channels[subs[sub_id]]
                    if ch['topic'] not in decoded:
                        decoded[ch['topic']] = deserialize(msg[13:], ch['schemaName'])
        assert sorted(decoded) == sorted(VIEW_TOPICS), 'no message on some channels'
        image = decoded['/ssm/camera/image_raw']
        assert (image.width, image.height, image.encoding) == (128, 128, 'mono8')
        assert decoded['/ssm/controller/state'].data in ('tracking', 'lost')
        assert list(decoded['/ssm/vehicle/tyre_state'].name)[:2] == ['front_slip_angle', 'rear_slip_angle']
        code, out, err = stop(proc) if proc.poll() is None else (proc.wait(), '', '')
    finally:
        ensure_stopped(proc)
    assert code in (0, 130), err
    logs = tmp_path / 'run' / 'logs'
    if record:  # the view forwarded the recorder's messages, and the bag is complete
        assert not (logs / 'view.log').exists()
        assert not (logs / 'recorder.log').exists()  # the recorder is in the plant's process
        text = (logs / 'vehicle_sim.log').read_text()
        tapped = [t for t in VIEW_TOPICS if t != '/ssm/vehicle/status']
        assert f'{len(VIEW_TOPICS)} channels, {len(tapped)} from the recorder' in text, text[-2000:]
        assert (tmp_path / 'run' / 'bag' / 'metadata.yaml').exists()
    else:
        assert (logs / 'view.log').exists()
