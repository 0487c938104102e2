"""Every node of the graph in one process: separate nodes, one context, one executor.

    python -m ssm_bringup.compose --nodes vehicle_sim,camera,controller,mocap,recorder \\
        --ros-args --params-file a.yaml --params-file b.yaml ...

What ``./scripts/run --compose`` starts instead of one process per node: speed over
isolation (no process hop per message; Fast DDS delivers inside the one participant).
The nodes are the same classes with the same names, topics and parameters (each takes
its own section of the parameter files); a failure of one ends them all. Exit codes as
``ssm_common.spin``: 0 the run is complete, 1 a node failed, 2 bad parameters,
128 + n stopped by signal n (with the plant; without it a stop by signal is 0, as for the
recorder alone).

``recorder`` beside ``vehicle_sim`` (``./scripts/run``'s default: ``--nodes
vehicle_sim,recorder``, and in ``--compose``) records the plant's four 1 kHz outputs and the
commands the plant receives from the plant's hands, not from DDS (``record_locally``).
``view`` beside ``recorder`` (``./scripts/run --foxglove`` when it records) is the live view
fed by the recorder's messages (``ssm_view.node``, ``tap``): one reader per topic instead of
two. The executor is ``--executor``, else the plant's ``ros.executor`` parameter when the
plant is in the process, else the recorder's ``executor`` (``--recorder-process own``: the
recorder's process, with the view), else ``events``.
"""
from __future__ import annotations

import argparse
import sys
import time

from ssm_common import spin


def _factories():
    """name -> factory(context, stop, built); each imports its node's module when called, so
    a process of a few nodes (the recorder with the view) loads only theirs."""

    def recorder(context, stop, built):
        from ssm_bag.errors import BagError
        from ssm_recorder.node import RecorderNode
        try:
            return RecorderNode(context=context, stop=stop)
        except BagError as exc:
            raise spin.NodeFailure(f'cannot record: {exc}') from exc

    def view(context, stop, built):
        from ssm_view.node import ViewNode
        return ViewNode(context, stop, tap=next((n for n in built if n.get_name() == 'recorder'),
                                                None))

    def vehicle_sim(context, stop, built):
        from ssm_vehicle_sim.node import VehicleSimNode
        return VehicleSimNode(context, stop)

    def camera(context, stop, built):
        from ssm_camera.node import CameraNode
        return CameraNode(context, stop)

    def controller(context, stop, built):
        from ssm_controller.node import ControllerNode
        return ControllerNode(context, stop)

    def mocap(context, stop, built):
        from ssm_mocap.node import MocapNode
        return MocapNode(context=context, stop=stop)
    return {'vehicle_sim': vehicle_sim, 'camera': camera, 'controller': controller,
            'mocap': mocap, 'recorder': recorder, 'view': view}


#: the order nodes are built in: the recorder before the view that taps it, the plant last
#: (it starts sim time once it sees the others, and is closed first)
BUILD_ORDER = ('recorder', 'view', 'camera', 'controller', 'mocap', 'vehicle_sim')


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


def record_locally(nodes) -> list[str]:
    """The recorder takes what the plant has in hand from the plant itself, not from DDS.

    With both in this process, each topic of ``ssm_vehicle_sim.node.LOCAL_TOPICS`` the
    recorder records (the plant's four 1 kHz outputs and the command it receives) is handed
    from the plant's callbacks to the recorder's (``hand_over``, ``take_locally``): no fifth
    DDS reader of those streams, no second delivery of the command. Returns the topics.
    """
    plant = next((n for n in nodes if n.get_name() == 'vehicle_sim'), None)
    recorder = next((n for n in nodes if n.get_name() == 'recorder'), None)
    if plant is None or recorder is None:
        return []
    from ssm_vehicle_sim.node import LOCAL_TOPICS
    taken = [t for t in LOCAL_TOPICS if t in recorder.recorded_topics()]
    for topic in taken:
        plant.hand_over(topic, recorder.take_locally(topic))
    if taken:
        recorder.get_logger().info(f'{len(taken)} topics from the plant in this process: '
                                   + ', '.join(taken))
    return taken


def process_executor(nodes) -> str:
    """The executor the nodes ask for: the plant's ``ros.executor`` (it paces the graph),
    else the recorder's ``executor``, else events."""
    by_name = {n.get_name(): n for n in nodes}
    if 'vehicle_sim' in by_name:
        return by_name['vehicle_sim'].params.ros.executor
    if 'recorder' in by_name:
        return by_name['recorder'].params.executor
    return 'events'


def run(names: list[str], ros_args: list[str], executor: str | None = None) -> int:
    factories = _factories()
    unknown = [n for n in names if n not in factories]
    if unknown:
        print(f'[compose] unknown node(s) {unknown}; known: {", ".join(factories)}', file=sys.stderr)
        return spin.EXIT_BAD_PARAMETERS

    def make_nodes(context, stop):
        built = []
        try:
            for name in sorted(names, key=BUILD_ORDER.index):
                built.append(factories[name](context, stop, built))
            record_locally(built)
        except BaseException:
            spin.close_nodes(built)  # the recorder closes its bag: nothing is left open
            for node in built:
                node.destroy_node()
            raise
        return built

    with_plant = 'vehicle_sim' in names
    return spin.run_nodes(make_nodes, name='compose', args=['compose'] + ros_args,
                          executor=executor or process_executor,
                          signal_exit=with_plant,
                          # without the plant the recorder's own drain finishes what was sent
                          on_signal_stop=_finish_pending if with_plant else None)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = argv[argv.index('--ros-args'):] if '--ros-args' in argv else []
    own = argv[:len(argv) - len(ros_args)]
    ap = argparse.ArgumentParser(prog='python -m ssm_bringup.compose', description=__doc__.splitlines()[0])
    ap.add_argument('--nodes', required=True, help='comma-separated node names')
    ap.add_argument('--executor', choices=spin.EXECUTORS + (spin.BATCH,),
                    help='default: the plant\'s ros.executor parameter, without the plant the '
                         'recorder\'s executor parameter, else events')
    args = ap.parse_args(own)
    return run([n for n in args.nodes.split(',') if n], ros_args, args.executor)


if __name__ == '__main__':
    sys.exit(main())
