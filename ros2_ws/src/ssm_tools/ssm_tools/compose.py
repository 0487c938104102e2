"""Every node of the graph in one process: separate nodes, one context, one executor.

    python -m ssm_tools.compose --nodes vehicle_sim,camera,controller,mocap,recorder \\
        --ros-args --params-file a.yaml --params-file b.yaml ...

What ``./scripts/run --compose`` starts instead of one process per node: speed over
isolation (no process hop per message; Fast DDS delivers inside the one participant).
The nodes are the same classes with the same names, topics and parameters (each takes
its own section of the parameter files); a failure of one ends them all. Exit codes as
``ssm_common.spin``: 0 the run is complete, 1 a node failed, 2 bad parameters,
128 + n stopped by signal n.
"""
from __future__ import annotations

import argparse
import signal
import sys
import time
import traceback

import rclpy
from rclpy.signals import SignalHandlerOptions

from ssm_common import spin
from ssm_common.params import ParameterError


def _factories():
    from ssm_camera.node import CameraNode
    from ssm_controller.node import ControllerNode
    from ssm_mocap.node import MocapNode
    from ssm_tools.errors import BagError
    from ssm_tools.recorder_node import RecorderNode
    from ssm_vehicle_sim.node import VehicleSimNode

    def recorder(context, stop):
        try:
            return RecorderNode(context=context)
        except BagError as exc:
            raise spin.NodeFailure(f'cannot record: {exc}') from exc
    return {'vehicle_sim': VehicleSimNode, 'camera': CameraNode, 'controller': ControllerNode,
            'mocap': lambda context, stop: MocapNode(context=context, stop=stop),
            'recorder': recorder}


def _finish_pending(ex, nodes, idle_s: float = 0.3, limit_s: float = 2.0) -> None:
    """Stopped by a signal: the plant produces nothing more, the others finish what it sent.

    As with separate processes (the launcher stops the plant first): the camera and the
    controller answer the states already published, so the bag is complete up to the stop.
    Spins until no callback ran for ``idle_s`` (at most ``limit_s``).
    """
    plant = [n for n in nodes if n.get_name() == 'vehicle_sim']
    for n in plant:
        ex.remove_node(n)
    recorder = next((n for n in nodes if hasattr(n, 'core') and hasattr(n.core, 'counts')), None)

    def activity() -> int:
        return sum(recorder.core.counts.values()) if recorder is not None else 0
    start = idle = time.monotonic()
    seen = activity()
    while time.monotonic() - start < limit_s and time.monotonic() - idle < idle_s:
        ex.spin_once(timeout_sec=0.02)
        now = activity()
        if now != seen:
            seen, idle = now, time.monotonic()


def run(names: list[str], ros_args: list[str], executor: str = 'events') -> int:
    factories = _factories()
    unknown = [n for n in names if n not in factories]
    if unknown:
        print(f'[compose] unknown node(s) {unknown}; known: {", ".join(factories)}', file=sys.stderr)
        return spin.EXIT_BAD_PARAMETERS
    context = rclpy.Context()
    rclpy.init(args=['compose'] + ros_args, context=context,
               signal_handler_options=SignalHandlerOptions.NO)
    stop = spin.StopFlag()

    def on_signal(signum, _frame):
        stop.signal = signum
        stop.event.set()

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    nodes = []
    code = spin.EXIT_OK
    try:
        try:
            # the plant last: it starts sim time once it sees the others
            for name in sorted(names, key=lambda n: n == 'vehicle_sim'):
                nodes.append(factories[name](context, stop))
        except ParameterError as exc:
            print(f'[compose] parameter error: {exc}', file=sys.stderr, flush=True)
            return spin.EXIT_BAD_PARAMETERS
        ex = spin.make_executor(executor, context)
        for node in nodes:
            ex.add_node(node)
        while not stop.event.is_set() and context.ok():
            ex.spin_once(timeout_sec=0.1)
        if stop.failure is not None:
            print(f'[compose] error: {stop.failure}', file=sys.stderr, flush=True)
            code = spin.EXIT_FAILURE
        elif stop.signal is not None:
            code = 128 + stop.signal
            _finish_pending(ex, nodes)
        for node in nodes:
            try:
                ex.remove_node(node)
            except Exception:  # noqa: BLE001 - already removed (the plant, after a signal)
                pass
        for node in reversed(nodes):  # plant first, recorder last (it drains)
            closer = getattr(node, 'close', None)
            if callable(closer):
                closer()
    except spin.NodeFailure as exc:
        print(f'[compose] error: {exc}', file=sys.stderr, flush=True)
        code = spin.EXIT_FAILURE
    except Exception:  # noqa: BLE001 - last line of defence
        traceback.print_exc()
        print('[compose] error: unexpected exception (traceback above)', file=sys.stderr, flush=True)
        code = spin.EXIT_FAILURE
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        for node in nodes:
            try:
                node.destroy_node()
            except Exception:  # noqa: BLE001 - shutting down anyway
                pass
        rclpy.try_shutdown(context=context)
    return code


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = argv[argv.index('--ros-args'):] if '--ros-args' in argv else []
    own = argv[:len(argv) - len(ros_args)]
    ap = argparse.ArgumentParser(prog='python -m ssm_tools.compose', description=__doc__.splitlines()[0])
    ap.add_argument('--nodes', required=True, help='comma-separated node names')
    ap.add_argument('--executor', default='events', choices=spin.EXECUTORS)
    args = ap.parse_args(own)
    return run([n for n in args.nodes.split(',') if n], ros_args, args.executor)


if __name__ == '__main__':
    sys.exit(main())
