"""Parameters of the live view node (``view: ros__parameters:``)."""
from __future__ import annotations

from dataclasses import dataclass

from ssm_common.params import ParameterError, param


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

    def check(self) -> None:
        """The host must be a non-empty address."""
        if not self.host.strip():
            raise ParameterError('host: empty; give an address such as 127.0.0.1')
