"""Starting, watching and stopping the graph's node processes (as ``ros2 launch`` would).

Each node runs as its own process with its output captured in ``OUT/logs/<node>.log``.
``Graph.stop()`` stops them in a safe order (plant first so nothing new is produced,
recorder last so it drains everything), escalating SIGINT -> SIGTERM -> SIGKILL after
timeouts, and finally removes Fast DDS shared-memory segments left by killed processes.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from ssm_bringup.graph import PLANT, NodeSpec


@dataclass
class NodeProcess:
    """A running node: its spec, process and log file."""

    spec: NodeSpec
    argv: list[str]
    log_path: Path
    proc: subprocess.Popen | None = None
    stopped_by_us: bool = False
    #: the other nodes this process runs beside its own (the recorder in the plant's)
    hosts: tuple[str, ...] = ()
    _log: object = field(default=None, repr=False)

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def label(self) -> str:
        """The node's name, with the nodes it hosts: ``vehicle_sim (with recorder)``."""
        return self.name + (f' (with {", ".join(self.hosts)})' if self.hosts else '')

    def start(self, env: dict[str, str]) -> None:
        self._log = open(self.log_path, 'wb')  # noqa: SIM115 - closed in close()
        self.proc = subprocess.Popen(self.argv, stdout=self._log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, env=env, start_new_session=True,
                                     preexec_fn=_terminate_with_parent)

    def poll(self) -> int | None:
        return None if self.proc is None else self.proc.poll()

    def signal(self, sig: int) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.stopped_by_us = True
            try:
                os.kill(self.proc.pid, sig)
            except ProcessLookupError:
                pass

    def wait(self, timeout: float) -> int | None:
        if self.proc is None:
            return None
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    def close(self) -> None:
        if self._log is not None:
            self._log.close()
            self._log = None

    def last_lines(self, n: int = 15) -> list[str]:
        """The last ``n`` lines the node printed."""
        try:
            with open(self.log_path, 'rb') as fh:
                tail = deque(fh, maxlen=n)
        except OSError:
            return []
        return [line.decode(errors='replace').rstrip() for line in tail]


def _terminate_with_parent() -> None:
    """In the child, before exec: get SIGTERM when the launcher dies, however it dies.

    The nodes run in their own sessions (so a Ctrl-C in the terminal reaches only the
    launcher, which stops them in order); without this a SIGKILLed launcher would leave
    them running. Linux only (prctl PR_SET_PDEATHSIG); elsewhere a no-op.
    """
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass


def executable_path(spec: NodeSpec) -> str:
    """Installed console script of a node (what ``ros2 run`` would execute)."""
    from ament_index_python.packages import get_package_prefix
    path = Path(get_package_prefix(spec.package)) / 'lib' / spec.package / spec.executable
    if not path.exists():
        raise FileNotFoundError(f'{path} is missing: rebuild the workspace (./scripts/run does it)')
    return str(path)


def node_argv(spec: NodeSpec, param_files: Sequence[Path]) -> list[str]:
    """Command line of one node: executable, node name remap and parameter files."""
    argv = [executable_path(spec), '--ros-args', '-r', f'__node:={spec.name}']
    for p in param_files:
        argv += ['--params-file', str(p)]
    return argv


#: exit codes of a node we stopped with a signal: clean (0), or by the signal (plant: 128 + n)
_STOPPED_CODES = (0, -signal.SIGINT, -signal.SIGTERM, 128 + signal.SIGINT, 128 + signal.SIGTERM)


#: wall time within which ``Graph.stop`` ends every node [s] (the issue asks for 5 s in all)
STOP_BUDGET_S = 4.6
#: fractions of the budget at which a node still running gets SIGTERM, then SIGKILL (the
#: recorder's drain, up to its drain_timeout of 2 s after SIGINT, ends well before)
TERM_AT, KILL_AT = 0.65, 0.9


class Graph:
    """The set of node processes of one run."""

    def __init__(self, nodes: list[NodeProcess]) -> None:
        self.nodes = nodes

    def start(self, env: dict[str, str]) -> None:
        """Start every node; the plant last (it waits for the others anyway)."""
        for n in sorted(self.nodes, key=lambda n: n.name == PLANT):
            n.start(env)

    def by_name(self, name: str) -> NodeProcess:
        return next(n for n in self.nodes if n.name == name)

    def first_failure(self) -> NodeProcess | None:
        """A node that ended on its own before being asked to (any exit code), or failed."""
        for n in self.nodes:
            code = n.poll()
            if code is None:
                continue
            if n.name == PLANT and code == 0:
                continue  # the plant ends by itself when the run is complete
            if not n.stopped_by_us or code not in _STOPPED_CODES:
                return n
        return None

    def stop(self, first_signal: int = signal.SIGINT, budget: float = STOP_BUDGET_S) -> dict[str, int | None]:
        """Stop all nodes within ``budget`` wall seconds and return their exit codes.

        Order: the plant first (nothing new is produced; it gets a quarter of the budget),
        then the other nodes, the recorder last (it drains what was already delivered).
        Whatever still runs at ``TERM_AT`` of the budget gets SIGTERM, at ``KILL_AT`` SIGKILL,
        so a stuck node can never hold the run beyond ``budget`` (plus the shared-memory
        clean-up).
        """
        t0 = time.monotonic()
        order = sorted(self.nodes, key=lambda n: (n.name != PLANT, n.name == 'recorder'))
        for n in order:
            n.signal(first_signal)
            if n.name == PLANT:
                n.wait(0.25 * budget)
        for sig, at in ((signal.SIGTERM, TERM_AT), (signal.SIGKILL, KILL_AT)):
            _wait_all(order, t0 + at * budget)
            for n in order:
                n.signal(sig)  # no-op for a node that has ended
        _wait_all(order, t0 + budget)
        codes = {n.name: n.poll() for n in self.nodes}
        for n in self.nodes:
            n.close()
        clean_shared_memory()
        return codes


def _wait_all(nodes: Sequence[NodeProcess], deadline: float) -> None:
    for n in nodes:
        n.wait(max(0.0, deadline - time.monotonic()))


def fastdds_tool() -> str | None:
    """The ``fastdds`` command line tool: beside this Python (the venv's wheels), else on PATH."""
    beside = Path(sys.executable).parent / 'fastdds'
    if beside.exists():
        return str(beside)
    return shutil.which('fastdds')


def clean_shared_memory() -> int | None:
    """Remove Fast DDS shared-memory segments whose owners are gone (``fastdds shm clean``).

    Returns the number of zombie segments removed, or None when the tool is missing or failed.
    """
    tool = fastdds_tool()
    if tool is None:
        return None
    try:
        res = subprocess.run([tool, 'shm', 'clean'], capture_output=True, text=True,
                             stdin=subprocess.DEVNULL, timeout=20, check=False)
    except (OSError, subprocess.TimeoutExpired):
        return None
    m = re.search(r'(\d+) zombie segments cleaned', res.stdout)
    return int(m.group(1)) if m else None

def plant_stats(log: Path) -> dict | None:
    """The plant's ``run stats:`` JSON object from its log, or None."""
    from ssm_vehicle_sim.node import STATS_PREFIX  # the plant log's contract

    try:
        text = log.read_text(errors='replace')
    except OSError:
        return None
    for line in reversed(text.splitlines()):
        i = line.find(STATS_PREFIX)
        if i >= 0:
            try:  # raw_decode: a colour reset or a format suffix may follow the object
                stats, _ = json.JSONDecoder().raw_decode(line, i + len(STATS_PREFIX))
            except ValueError:
                return None  # cut short (a full disk): no figures rather than no run.json
            return stats if isinstance(stats, dict) else None
    return None
