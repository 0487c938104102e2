"""Parameters of the live view node (``view: ros__parameters:``)."""
from __future__ import annotations

from dataclasses import dataclass

from ssm_common.params import ParameterError, param
from ssm_common.topics import DEFAULT_TOPICS

#: every topic the view can serve: what the recorder records, and the plant's status
VIEWABLE_TOPICS: tuple[str, ...] = DEFAULT_TOPICS + ('/ssm/vehicle/status',)
#: what it serves by default: the topics the shipped layout (foxglove/ssm.json) shows, the
#: camera's intrinsics and the plant's status. The 1 kHz streams the layout does not show
#: (/clock, joint_states, the command: the controller log carries the steering and arm angles
#: at 100 Hz) are left out because every subscriber of a 1 kHz stream costs the graph's
#: writers a delivery per message even when the view drops it (docs/BENCHMARK.md, foxglove).
LAYOUT_TOPICS: tuple[str, ...] = (
    '/ssm/vehicle/odom', '/ssm/vehicle/tyre_state', '/ssm/camera/image_raw',
    '/ssm/camera/camera_info', '/ssm/controller/log', '/ssm/controller/state',
    '/ssm/mocap/markers', '/ssm/vehicle/status')


@dataclass(frozen=True)
class ViewParams:
    """Where the Foxglove WebSocket server listens and how much of the graph it forwards."""

    host: str = param('127.0.0.1', 'address the Foxglove WebSocket server binds to (127.0.0.1: '
                      'this machine only; 0.0.0.0 or a LAN address lets anyone who reaches it '
                      'watch every topic, without authentication)')
    port: int = param(8765, 'TCP port of the Foxglove WebSocket server (0: any free one)',
                      low=0, high=65535)
    image_rate: float = param(30.0, 'highest rate at which camera frames are forwarded, wall '
                              'clock', unit='Hz', low=0.1, high=1000.0)
    scalar_rate: float = param(100.0, 'highest rate at which each 1 kHz and 240 Hz stream is '
                               'forwarded, wall clock (slower topics pass whole)', unit='Hz',
                               low=0.1, high=1000.0)
    topics: tuple[str, ...] = param(LAYOUT_TOPICS, 'topics served (default: those the layout '
                                    'shows; any of ' + ', '.join(VIEWABLE_TOPICS) + ')')

    def check(self) -> None:
        """The host must be a non-empty address; the topics known, unique and not none."""
        if not self.host.strip():
            raise ParameterError('host: empty; give an address such as 127.0.0.1')
        if not self.topics:
            raise ParameterError('topics: empty; give at least one of ' +
                                 ', '.join(VIEWABLE_TOPICS))
        unknown = [t for t in self.topics if t not in VIEWABLE_TOPICS]
        if unknown:
            raise ParameterError(f'topics: {", ".join(unknown)} cannot be served; allowed: ' +
                                 ', '.join(VIEWABLE_TOPICS))
        if len(set(self.topics)) != len(self.topics):
            twice = sorted({t for t in self.topics if self.topics.count(t) > 1})
            raise ParameterError(f'topics: {", ".join(twice)} given twice')
