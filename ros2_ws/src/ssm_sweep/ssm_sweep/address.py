"""Is a Dask scheduler listening? Asked with one TCP connect, before anything heavy loads.

Dask's own ``Client(address, timeout=T)`` retries with back-off for about twice ``T`` and
more, and importing Dask takes seconds on a loaded machine; a refused address is known at
once, a silent host after ``CONNECT_TIMEOUT_S``. Standard library only, so ``scripts/sweep``
can ask before it imports the rest.
"""
from __future__ import annotations

import socket

from ssm_sweep.errors import EngineError

CONNECT_TIMEOUT_S = 5.0


def probe(scheduler: str) -> None:
    """Fail fast (``EngineError``) when nothing listens at a ``tcp://HOST:PORT`` address:
    Dask's own connect retries for twice its timeout and more."""
    host, _, port = scheduler.removeprefix('tcp://').rpartition(':')
    if not scheduler.startswith('tcp://') or not port.isdigit():
        if '://' in scheduler:
            return  # another transport (tls://, ucx://): left to Dask
        raise EngineError(f'--scheduler {scheduler!r}: expected tcp://HOST:PORT')
    try:
        socket.create_connection((host.strip('[]'), int(port)), timeout=CONNECT_TIMEOUT_S).close()
    except OSError as exc:
        raise EngineError(f'Dask scheduler {scheduler} is unreachable ({exc.strerror or exc}); '
                          f'start it with `dask scheduler` and check the address') from exc
