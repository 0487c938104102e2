"""``./scripts/run --foxglove PORT``: the live view's port, parameters and own process.

Where the view runs is the launcher's choice (``launcher.node_processes``): recording,
beside the recorder on the recorder's messages, in the plant's process (``ssm_bringup.compose
--nodes vehicle_sim,recorder,view``) or with ``--recorder-process own`` in the recorder's
(``--nodes recorder,view``); with ``--compose``, a node of the one process; with
``--no-record``, the process of its own that ``own_process`` describes.
"""
from __future__ import annotations

import socket
from pathlib import Path

from ssm_bringup import graph as graph_desc
from ssm_bringup.processes import NodeProcess, node_argv

#: the view node (package ssm_view), started alone with ``--no-record``
VIEW_SPEC = graph_desc.NodeSpec(name='view', package='ssm_view', executable='view', params=(),
                                params_class='ssm_view.core.params:ViewParams')


class PortError(ValueError):
    """``--foxglove PORT`` cannot be served; the message names the port and what to give."""


def check_port(port: int | None) -> None:
    """Refuse a port out of range or taken, before anything starts (a view that cannot serve
    would end the run once the graph is up). None: no live view; 0: any free port.

    Raises:
        PortError: out of 0..65535, or the view's bind address has it in use.
    """
    if port is None:
        return
    if not 0 <= port <= 65535:
        raise PortError(f'--foxglove {port}: expected a TCP port 0..65535 (0: any free one)')
    if port == 0:
        return
    from ssm_view.core.params import ViewParams
    host = ViewParams().host
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as servers do: TIME_WAIT is free
        try:
            s.bind((host, port))
        except OSError as exc:
            raise PortError(f'--foxglove {port}: cannot serve on {host}:{port} '
                            f'({exc.strerror}); give another port, e.g. --foxglove '
                            f'{port + 1}') from exc


def params_file(port: int, out: Path) -> Path:
    """The view's parameters (OUT/view_overrides.yaml), for whichever process hosts it."""
    return graph_desc.write_params_file(out / 'view_overrides.yaml', {'view': {'port': port}})


def own_process(view: Path, out: Path) -> NodeProcess:
    """``--foxglove PORT --no-record``: the view as a process of its own, beside the graph but
    not of it (the plant neither waits for it nor follows it), subscribed to the topics it
    serves; ``view`` is its parameter file, its log OUT/logs/view.log."""
    return NodeProcess(VIEW_SPEC, node_argv(VIEW_SPEC, [view]), out / 'logs' / 'view.log')
