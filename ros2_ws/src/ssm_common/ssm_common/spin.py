"""Running a node: executor choice, clean shutdown on SIGINT/SIGTERM, exit codes.

Measured with the rclpy 7.1.x wheels: ``EventsExecutor.spin()`` ignores SIGINT and
SIGTERM (the C++ loop never returns to Python), and ``shutdown()`` from another thread
can hang. ``spin_once(timeout_sec=...)`` in a Python loop with our own signal flag works
for both executors at negligible idle cost (0.03 s CPU in 2 s), so every node runs that way
(the recorder's ``batch`` executor too: ``ssm_common.batch_executor``).

Exit codes (documented in the README): 0 finished or stopped by a signal, 1 runtime
failure (the node says why), 2 bad parameters. A node whose end is meaningful (the plant:
0 means "the run is complete") passes ``signal_exit=True`` and exits 128 + signal number
(130 SIGINT, 143 SIGTERM) when a signal stopped it, so its supervisor can tell the two apart.

A process still alive ``STOP_GRACE_S`` after its first stop signal (shutdown stuck in the
middleware, say) ends itself with ``os._exit(128 + signal)``: with the launcher alive it
would have been killed after its own stop budget anyway, and an orphan (launcher killed,
the node got SIGTERM through PR_SET_PDEATHSIG) has nobody else to do it.
"""
from __future__ import annotations

import os
import signal
import sys
import threading
import traceback
from typing import Callable, Sequence

import rclpy
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from ssm_common.params import ParameterError

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_BAD_PARAMETERS = 2

EXECUTORS = ('events', 'single_threaded')
#: ``ssm_common.batch_executor.BatchExecutor``: raw subscriptions taken in batches, for a node
#: that only records (the recorder); not among ``EXECUTORS``, which suit every node
BATCH = 'batch'

#: Longest life after the first SIGINT/SIGTERM [s]; longer than the launcher's stop budget
#: (``ssm_bringup.processes.STOP_BUDGET_S``), so a supervised stop never reaches it.
STOP_GRACE_S = 10.0


def _exit_if_still_alive(name: str, signum: int) -> None:
    print(f'[{name}] error: still not stopped {STOP_GRACE_S:.0f} s after '
          f'{signal.Signals(signum).name}; exiting without cleaning up', file=sys.stderr, flush=True)
    os._exit(128 + signum)


class NodeFailure(RuntimeError):
    """Raised (or stored with ``fail``) by a node that cannot go on; ends the process with 1."""


class StopFlag:
    """Set by a signal, by the node when its work is done, or by a failure."""

    def __init__(self) -> None:
        self.event = threading.Event()
        self.failure: str | None = None
        self.signal: int | None = None

    def finish(self) -> None:
        """The node's job is done (for example the configured duration is reached)."""
        self.event.set()

    def fail(self, reason: str) -> None:
        """The node cannot go on; the process exits 1 after printing ``reason``."""
        if self.failure is None:
            self.failure = reason
        self.event.set()


def make_executor(kind: str, context) -> Executor:
    """An executor of the given kind (``events``, ``single_threaded`` or ``batch``)."""
    if kind == BATCH:
        from ssm_common.batch_executor import BatchExecutor
        return BatchExecutor(context=context)
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    if kind == 'single_threaded':
        return SingleThreadedExecutor(context=context)
    raise ParameterError(f'executor: {kind!r} is not one of {", ".join(EXECUTORS + (BATCH,))}')


def run(make_node: Callable[[object, StopFlag], Node], *, name: str,
        args: Sequence[str] | None = None, executor: str | Callable[[Node], str] = 'events',
        signal_exit: bool = False,
        on_signal_stop: Callable[[Executor, list[Node]], None] | None = None) -> int:
    """Initialise rclpy, build the node with ``make_node(context, stop)``, spin until stopped.

    ``executor`` is a kind or a function of the built node returning the kind (so that it
    can be a node parameter). Returns the process exit code; ``main()`` functions do
    ``sys.exit(run(...))``. With ``signal_exit`` a stop by SIGINT / SIGTERM returns
    128 + the signal number instead of 0 (see the module docstring); ``on_signal_stop`` as
    in ``run_nodes``.
    """
    kind = (lambda nodes: executor(nodes[0])) if callable(executor) else executor
    return run_nodes(lambda context, stop: [make_node(context, stop)], name=name,
                     args=list(sys.argv if args is None else args), executor=kind,
                     signal_exit=signal_exit, on_signal_stop=on_signal_stop)


def close_nodes(nodes: Sequence[Node]) -> None:
    """Call each node's ``close()``, if it has one, in reverse order of creation."""
    for node in reversed(nodes):
        closer = getattr(node, 'close', None)
        if callable(closer):
            closer()


def run_nodes(make_nodes: Callable[[object, StopFlag], list[Node]], *, name: str,
              args: Sequence[str], executor: str | Callable[[list[Node]], str] = 'events',
              signal_exit: bool = False,
              on_signal_stop: Callable[[Executor, list[Node]], None] | None = None) -> int:
    """``run`` for one or more nodes sharing one context and one executor.

    ``on_signal_stop(executor, nodes)`` runs when a signal stopped the spin, before the nodes
    are closed (``ssm_bringup.compose`` lets the others finish what the plant sent). Nodes are
    closed (their ``close()``, if any) in reverse order of creation, then destroyed.
    """
    context = rclpy.Context()
    try:
        rclpy.init(args=list(args), context=context, signal_handler_options=SignalHandlerOptions.NO)
    except RuntimeError as exc:  # rclpy's RCLError: the --ros-args cannot be used
        why = str(exc).split(', at ')[0].removeprefix('failed to initialize rcl: ')
        print(f'[{name}] bad command line: {why}', file=sys.stderr, flush=True)
        return EXIT_BAD_PARAMETERS
    stop = StopFlag()

    def on_signal(signum, _frame):
        if stop.signal is None:
            grace = threading.Timer(STOP_GRACE_S, _exit_if_still_alive, args=(name, signum))
            grace.daemon = True
            grace.start()
        stop.signal = signum
        stop.event.set()

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    nodes: list[Node] = []
    code = EXIT_OK
    try:
        try:
            nodes = list(make_nodes(context, stop))
        except ParameterError as exc:
            print(f'[{name}] parameter error: {exc}', file=sys.stderr, flush=True)
            return EXIT_BAD_PARAMETERS
        ex = make_executor(executor(nodes) if callable(executor) else executor, context)
        for node in nodes:
            ex.add_node(node)
        while not stop.event.is_set() and context.ok():
            ex.spin_once(timeout_sec=0.1)
        if stop.failure is not None:
            print(f'[{name}] error: {stop.failure}', file=sys.stderr, flush=True)
            code = EXIT_FAILURE
        elif stop.signal is not None:
            if signal_exit:
                code = 128 + stop.signal
            if on_signal_stop is not None:
                on_signal_stop(ex, nodes)
        close_nodes(nodes)
    except NodeFailure as exc:
        print(f'[{name}] error: {exc}', file=sys.stderr, flush=True)
        code = EXIT_FAILURE
    except Exception:  # noqa: BLE001 - last line of defence: say what happened, exit 1
        traceback.print_exc()
        print(f'[{name}] error: unexpected exception (traceback above)', file=sys.stderr, flush=True)
        code = EXIT_FAILURE
    finally:
        # our handlers stay until the nodes and the context are gone: a supervisor's SIGTERM
        # that lands during this clean-up (its stop budget escalates while a loaded machine
        # is still destroying the nodes) only sets the flag, where the default action killed
        # the process with -15 (seen in a stress round); STOP_GRACE_S still bounds the exit
        for node in nodes:
            try:
                node.destroy_node()
            except Exception:  # noqa: BLE001 - shutting down anyway
                pass
        rclpy.try_shutdown(context=context)
        for s, h in old.items():
            signal.signal(s, h)
    return code
