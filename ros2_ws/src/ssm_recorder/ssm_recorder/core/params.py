"""Parameters of the recorder node: one frozen dataclass, defaults in config/recorder.yaml."""
from __future__ import annotations

from dataclasses import dataclass

from ssm_common.params import ParameterError, param
from ssm_common.topics import DEFAULT_TOPICS, TopicSpec, UnknownTopicTypeError, spec_for


@dataclass(frozen=True)
class RecorderParams:
    """Parameters of the ``recorder`` node (defaults in config/recorder.yaml)."""

    output_dir: str = param('bag', 'bag directory to create (metadata.yaml + one .mcap); must '
                            'not exist or be empty', unit='path')
    topics: tuple[str, ...] = param(DEFAULT_TOPICS, 'topics to record; a topic outside the '
                                    'contract table is given as name:pkg/msg/Type')
    progress_topic: str = param('/ssm/recorder/progress', 'where lockstep progress '
                                '(rosgraph_msgs/Clock) is published')
    progress_period_steps: int = param(10, 'publish progress every this many /clock steps',
                                       unit='steps', low=1, high=1000)
    max_chunk_bytes: int = param(1 << 20, 'close an MCAP chunk (hand it to the OS) once it '
                                 'holds this many bytes', unit='B', low=4096, high=64 << 20)
    max_chunk_age: float = param(0.5, 'close an MCAP chunk once its oldest message is this '
                                 'old (bounds the loss of a killed recorder)', unit='s',
                                 low=0.01, high=10.0)
    compression: str = param('zstd', 'chunk compression inside the MCAP file (zstd: a high-speed '
                             'bag ~23x smaller for no more recorder CPU; lz4: ~12x)',
                             choices=('none', 'zstd', 'lz4'))
    drain_timeout: float = param(2.0, 'on SIGINT/SIGTERM keep taking already-delivered messages '
                                 'until the topics are idle for 0.3 s, at most this long',
                                 unit='s', low=0.0, high=30.0)
    wait_for_publishers: bool = param(True, 'report no lockstep progress until every recorded '
                                      'stream (a topic with a stamp grid) has a publisher, so a '
                                      'late DDS match loses nothing; off to record streams that '
                                      'may never be published')
    executor: str = param('batch', 'rclpy executor of a recorder in a process of its own '
                          '(--recorder-process own, scripts/node recorder; beside the plant the '
                          'plant\'s ros.executor runs both). batch: every queue with data taken '
                          'empty, passes at least 5 ms apart, the least CPU; see '
                          'ssm_common.batch_executor',
                          choices=('batch', 'events', 'single_threaded'))
    native: bool = param(True, 'record through the C hot path (ssm_recorder._native: the other '
                         'nodes\' topics taken from rcl in a thread without the GIL, the chunks '
                         'built in C; the same bag, byte for byte); false, or where it is not '
                         'built, the Python core')
    custom_data: str = param('', 'comma-separated key=value pairs for metadata.yaml '
                             'custom_data (e.g. l_f=0.075,l_r=0.15 for the analysis)')

    def check(self) -> None:
        """Cross-field rules: topics unique and known (or typed), custom_data well formed."""
        names = [t.split(':', 1)[0] for t in self.topics]
        if len(set(names)) != len(names):
            raise ParameterError(f'topics: a topic is listed twice in {list(self.topics)}')
        for entry in self.topics:
            name, _, msgtype = entry.partition(':')
            try:
                spec_for(name, msgtype or None)
            except UnknownTopicTypeError as exc:
                raise ParameterError(f'topics: {exc}') from exc
        for kv in self._custom_items():
            if '=' not in kv or not kv.split('=', 1)[0].strip():
                raise ParameterError(f'custom_data: {kv!r} is not key=value')

    def topic_specs(self) -> list[TopicSpec]:
        """The specs of the topics to record, in the order given."""
        out = []
        for entry in self.topics:
            name, _, msgtype = entry.partition(':')
            out.append(spec_for(name, msgtype or None))
        return out

    def _custom_items(self) -> list[str]:
        return [kv for kv in self.custom_data.split(',') if kv.strip()]

    def custom_dict(self) -> dict[str, str]:
        """``custom_data`` as a mapping."""
        return {k.strip(): v.strip() for k, v in (kv.split('=', 1) for kv in self._custom_items())}
