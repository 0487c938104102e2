"""Every node of the graph in one process: separate nodes, one context, one executor.

    python -m ssm_bringup.compose --nodes vehicle_sim,camera,controller,mocap,recorder \\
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
import sys
import time

from ssm_common import spin


def _factories():
    from ssm_camera.node import CameraNode
    from ssm_controller.node import ControllerNode
    from ssm_mocap.node import MocapNode
    from ssm_bag.errors import BagError
    from ssm_recorder.node import RecorderNode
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

    def make_nodes(context, stop):
        # the plant last: it starts sim time once it sees the others (and is closed first)
        return [factories[name](context, stop) for name in sorted(names, key=lambda n: n == 'vehicle_sim')]

    return spin.run_nodes(make_nodes, name='compose', args=['compose'] + ros_args,
                          executor=executor, signal_exit=True, on_signal_stop=_finish_pending)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = argv[argv.index('--ros-args'):] if '--ros-args' in argv else []
    own = argv[:len(argv) - len(ros_args)]
    ap = argparse.ArgumentParser(prog='python -m ssm_bringup.compose', description=__doc__.splitlines()[0])
    ap.add_argument('--nodes', required=True, help='comma-separated node names')
    ap.add_argument('--executor', default='events', choices=spin.EXECUTORS)
    args = ap.parse_args(own)
    return run([n for n in args.nodes.split(',') if n], ros_args, args.executor)


if __name__ == '__main__':
    sys.exit(main())
