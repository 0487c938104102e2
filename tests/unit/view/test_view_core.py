"""ssm_view's ROS-free core: decimation intervals, the decimator, the stamp reader, params."""
from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from ssm_common import raw_cdr
from ssm_common.params import ParameterError, flatten_defaults, flat_params, from_flat
from ssm_common.topics import TOPICS
from ssm_view.core.decimate import Decimator, header_stamp_ns, interval_for
from ssm_view.core.params import LAYOUT_TOPICS, VIEWABLE_TOPICS, ViewParams
from ssm_view.layout import referenced_paths, split_path


def test_intervals_frames_at_image_rate_fast_streams_at_scalar_rate_the_rest_whole():
    iv = {name: interval_for(spec, 30.0, 100.0) for name, spec in TOPICS.items()}
    assert iv['/ssm/camera/image_raw'] == pytest.approx(1 / 30)
    for fast in ('/clock', '/ssm/vehicle/odom', '/ssm/vehicle/joint_states',
                 '/ssm/vehicle/tyre_state', '/ssm/controller/command', '/ssm/mocap/markers'):
        assert iv[fast] == pytest.approx(0.01), fast
    for whole in ('/ssm/controller/log', '/ssm/controller/state', '/ssm/camera/camera_info',
                  '/ssm/vehicle/status'):
        assert iv[whole] == 0.0, whole


def test_decimator_passes_one_message_per_interval_of_the_wall_clock():
    now = [0]
    d = Decimator(10, now=lambda: now[0])  # a clock in ms: 100 Hz
    passed = []
    for k in range(1000):  # 1 kHz for 1 s
        now[0] = k
        passed.append(d.take())
    assert sum(passed) == 100 and d.dropped == 900
    assert [k for k, p in enumerate(passed) if p][:3] == [0, 10, 20]
    assert all(Decimator(0.0, now=lambda: 5.0).take() for _ in range(10))


def test_due_says_what_take_would_do_and_counts_nothing():
    now = [0]
    d = Decimator(10, now=lambda: now[0])
    assert d.due() and d.take()            # the first message always passes
    for k in (1, 5, 9):
        now[0] = k
        assert not d.due()
    assert d.passed == 1 and d.dropped == 0  # due() counted nothing
    now[0] = 10
    assert d.due() and d.take() and not d.due()


@pytest.mark.parametrize('t_ns', [0, 1, 999_999_999, 1_000_000_000, 7_123_456_789])
def test_header_stamp_of_the_hot_path_writers(t_ns):
    assert header_stamp_ns(raw_cdr.JointStateWriter(['a']).pack(t_ns, [1.0])) == t_ns
    assert header_stamp_ns(raw_cdr.ClockWriter().pack(t_ns)) == t_ns


def test_header_stamp_big_endian_and_short_input():
    data = b'\x00\x00\x00\x00' + (3).to_bytes(4, 'big') + (5).to_bytes(4, 'big')
    assert header_stamp_ns(data) == 3_000_000_005
    with pytest.raises(ValueError, match='no stamp'):
        header_stamp_ns(b'\x00\x01\x00\x00\x01')


def test_params_yaml_mirrors_the_dataclass_and_bad_values_are_refused():
    path = Path(__file__).resolve().parents[3] / 'ros2_ws/src/ssm_view/config/view.yaml'
    doc = yaml.safe_load(path.read_text())
    plain = {k: list(v) if isinstance(v, tuple) else v for k, v in flatten_defaults(ViewParams).items()}
    assert flat_params(doc['view']['ros__parameters']) == plain
    with pytest.raises(ParameterError, match='port'):
        from_flat(ViewParams, {'port': 70000})
    with pytest.raises(ParameterError, match='host'):
        from_flat(ViewParams, {'host': ' '})
    with pytest.raises(ParameterError, match=r'topics: /ssm/nope cannot be served; allowed: /clock'):
        from_flat(ViewParams, {'topics': ['/ssm/vehicle/odom', '/ssm/nope']})
    with pytest.raises(ParameterError, match='topics: empty; give at least one of /clock'):
        from_flat(ViewParams, {'topics': []})
    with pytest.raises(ParameterError, match='topics: /clock given twice'):
        from_flat(ViewParams, {'topics': ['/clock', '/clock']})
    assert from_flat(ViewParams, {'topics': list(VIEWABLE_TOPICS)}).topics == VIEWABLE_TOPICS


def test_the_view_serves_by_default_every_topic_the_shipped_layout_shows():
    doc = json.loads((Path(__file__).resolve().parents[3] / 'foxglove' / 'ssm.json').read_text())
    shown = {split_path(path, set(VIEWABLE_TOPICS))[0] for path, _ in referenced_paths(doc)}
    shown |= {t for t in VIEWABLE_TOPICS if f'"{t}"' in json.dumps(doc)}  # panels naming a topic
    assert len(shown) >= 6, shown
    assert shown <= set(ViewParams().topics), shown - set(ViewParams().topics)
    # and nothing else of the 1 kHz streams: each costs the graph a delivery per message
    fast = {t for t in LAYOUT_TOPICS if TOPICS[t].grid == 'period' and TOPICS[t].period_ns == 1_000_000}
    assert fast <= shown, fast - shown


def test_every_series_of_the_shipped_layout_is_enabled_explicitly():
    # The current app defaults a series without `enabled` to shown; Foxglove Studio 1.x
    # (which renders docs/img/foxglove_layout.png) draws only series that say enabled: true.
    doc = json.loads((Path(__file__).resolve().parents[3] / 'foxglove' / 'ssm.json').read_text())
    panels = []

    def walk(node):
        if node.get('type') == 'panel':
            panels.append(node)
        for item in node.get('items', []):
            walk(item['content'])
    walk(doc['content'])
    series = [(p['title'], s) for p in panels if p['panelType'] in ('Plot', 'StateTransitions')
              for s in p['config']['paths']]
    assert len(series) >= 14, len(series)
    assert [t for t, s in series if s.get('enabled') is not True] == []
