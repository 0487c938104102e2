"""The Foxglove layout of ssm-sim (``foxglove/ssm.json``), built with foxglove-sdk's layouts.

    python -m ssm_view.layout runs/latest foxglove/ssm.json    # regenerate from a recorded bag

Panels: the camera image; the course as an XY plot of the CG (odometry) and the front and
rear axle markers (mocap); plots of the steering target vs the measured steering angle, the
arm angle and its target, the front and rear slip angles, the speed; the friction case and
the controller state as state transitions; the tape offset. The named scalars of a
``sensor_msgs/JointState`` (``/ssm/controller/log``, ``/ssm/vehicle/tyre_state``) are
addressed by index (``.position[i]``): the generator takes each name's index from the
recorded bag's first message, and ``referenced_paths`` lists every (topic, field path,
expected name) of a layout file so that a test can check them against a bag.
"""
from __future__ import annotations

import json
import re
import sys
from pathlib import Path
from typing import Any, Iterator

import foxglove.layouts as fl

from ssm_bag import Bag, bag_dir_of, open_bag

LOG, TYRE, STATUS = '/ssm/controller/log', '/ssm/vehicle/tyre_state', '/ssm/vehicle/status'
ODOM, MARKERS, IMAGE = '/ssm/vehicle/odom', '/ssm/mocap/markers', '/ssm/camera/image_raw'
STATE = '/ssm/controller/state'
#: a label "name (unit)" of a named scalar: the test checks ``name`` against ``name[i]``
_NAMED = re.compile(r'^(?P<topic>/[\w/]+)\.position\[(?P<i>\d+)\]$')


def named_indices(bag: Bag, topic: str) -> dict[str, int]:
    """Name -> index in ``position`` of a named-scalar topic, from its first message."""
    for _, msg in bag.read(topic):
        return {n: i for i, n in enumerate(msg.name)}
    raise ValueError(f'{topic} has no message in {bag.path}')


def _series(value: str, label: str, **kw: Any) -> fl.PlotSeries:
    # enabled=True is the current app's default, but Foxglove Studio 1.x draws only series
    # that say so (its Plot panel skips `!path.enabled`): explicit, it is right for both.
    return fl.PlotSeries(value=value, label=label, timestamp_method='receiveTime',
                         enabled=True, **kw)


def build(bag: Bag) -> fl.Layout:
    """The layout, with the named-scalar indices of ``bag``."""
    log, tyre = named_indices(bag, LOG), named_indices(bag, TYRE)

    def named(topic: str, idx: dict[str, int], name: str) -> str:
        return f'{topic}.position[{idx[name]}]'

    image = fl.ImagePanel(title='camera (128x128, 1 kHz)',
                          config=fl.ImageConfig(image_mode=fl.ImageModeConfig(image_topic=IMAGE)))
    course = fl.PlotPanel(title='course: CG, front and rear axle markers [m]', config=fl.PlotConfig(
        x_axis_val='custom', axis_scales_mode='lockedScales', time_range='all', paths=[
            _series(f'{ODOM}.pose.pose.position.y', 'CG (odometry)',
                    x_value_path=f'{ODOM}.pose.pose.position.x', show_line=False),
            _series(f'{MARKERS}.poses[0].position.y', 'front axle marker (mocap)',
                    x_value_path=f'{MARKERS}.poses[0].position.x', show_line=False),
            _series(f'{MARKERS}.poses[1].position.y', 'rear axle marker (mocap)',
                    x_value_path=f'{MARKERS}.poses[1].position.x', show_line=False)],
        x_axis_label='x [m]', y_axis_label='y [m]'))

    def plot(title: str, *series: fl.PlotSeries, unit: str) -> fl.PlotPanel:
        return fl.PlotPanel(title=title, config=fl.PlotConfig(
            paths=list(series), y_axis_label=unit, is_synced=True, show_legend=True))

    steer = plot('rear steering: target vs measured',
                 _series(named(LOG, log, 'steer_target'), 'steer_target'),
                 _series(named(LOG, log, 'steer_measured'), 'steer_measured'), unit='rad')
    arm = plot('camera arm', _series(named(LOG, log, 'arm_angle'), 'arm_angle'),
               _series(named(LOG, log, 'arm_target'), 'arm_target'), unit='rad')
    slip = plot('slip angles', _series(named(TYRE, tyre, 'front_slip_angle'), 'front_slip_angle'),
                _series(named(TYRE, tyre, 'rear_slip_angle'), 'rear_slip_angle'), unit='rad')
    speed = plot('speed', _series(named(TYRE, tyre, 'front_axle_speed'), 'front_axle_speed'),
                 _series(named(TYRE, tyre, 'rear_axle_speed'), 'rear_axle_speed'),
                 _series(f'{ODOM}.twist.twist.linear.x', 'CG forward (odometry)'), unit='m/s')
    offset = plot('tape offset', _series(named(LOG, log, 'tape_offset_px'), 'tape_offset_px'),
                  unit='px')
    states = fl.StateTransitionsPanel(title='friction case, controller state',
                                      config=fl.StateTransitionsConfig(is_synced=True, paths=[
        fl.StateTransitionsSeries(value=named(TYRE, tyre, 'friction_case'),
                                  label='friction_case', timestamp_method='receiveTime',
                                  enabled=True),
        fl.StateTransitionsSeries(value=f'{STATE}.data', label='controller state',
                                  timestamp_method='receiveTime', enabled=True)]))

    def col(*panels: fl.BasePanel) -> fl.SplitContainer:
        return fl.SplitContainer(direction='column',
                                 items=[fl.SplitItem(content=p) for p in panels])
    return fl.Layout(content=fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=1, content=col(image, course)),
        fl.SplitItem(proportion=1, content=col(steer, arm, offset)),
        fl.SplitItem(proportion=1, content=col(slip, speed, states))]))


def _walk(node: Any) -> Iterator[dict[str, Any]]:
    if isinstance(node, dict):
        yield node
        for v in node.values():
            yield from _walk(v)
    elif isinstance(node, list):
        for v in node:
            yield from _walk(v)


def referenced_paths(doc: dict[str, Any]) -> list[tuple[str, str]]:
    """Every (message path, label) a layout document references: series values, x paths
    and image topics (a bare topic path when a panel names a topic)."""
    out = []
    for d in _walk(doc):
        for key in ('value', 'xValuePath'):
            if isinstance(d.get(key), str) and d[key].startswith('/'):
                out.append((d[key], d.get('label', '') if key == 'value' else ''))
        if isinstance(d.get('imageTopic'), str):
            out.append((d['imageTopic'], ''))
    return out


def split_path(path: str, topics: set[str]) -> tuple[str, list[str | int]]:
    """``'/a/b.c[2].d'`` -> ``('/a/b', ['c', 2, 'd'])`` (the longest topic prefix)."""
    topic = max((t for t in topics if path == t or path.startswith(t + '.')), key=len,
                default=None)
    if topic is None:
        raise KeyError(f'{path}: no topic of the bag begins it')
    rest: list[str | int] = []
    for part in path[len(topic) + 1:].split('.') if path != topic else []:
        m = re.fullmatch(r'(\w+)((?:\[\d+\])*)', part)
        if m is None:
            raise KeyError(f'{path}: cannot read the field path part {part!r}')
        rest.append(m.group(1))
        rest += [int(i) for i in re.findall(r'\[(\d+)\]', m.group(2))]
    return topic, rest


def named_label(path: str) -> tuple[str, int] | None:
    """(topic, index) when ``path`` addresses a named scalar (``.position[i]``)."""
    m = _NAMED.match(path)
    return (m.group('topic'), int(m.group('i'))) if m else None


def main(argv: list[str] | None = None) -> int:
    """Write the layout built from a bag's named-scalar indices to a file."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print('usage: python -m ssm_view.layout BAG OUT.json', file=sys.stderr)
        return 2
    layout = build(open_bag(bag_dir_of(argv[0])))
    Path(argv[1]).write_text(json.dumps(json.loads(layout.to_json()), indent=1) + '\n')
    print(f'wrote {argv[1]}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
