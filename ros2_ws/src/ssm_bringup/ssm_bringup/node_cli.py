"""scripts/node NAME [ARGS ...]: start one node of the graph by hand, as `ros2 run` would.

    scripts/node vehicle_sim --ros-args -p sim.clock_mode:=realtime -p sim.duration:=5.0
    scripts/node controller --ros-args --params-file my_robot.yaml

NAME is a node of config/graph.yaml (the package and executable come from there), ARGS go
to the node unchanged. On a machine with ros2cli (an apt Jazzy) `ros2 run PACKAGE EXECUTABLE`
does the same; the PyPI set-up has no ros2cli, hence this command. The node runs in the
caller's ROS_DOMAIN_ID; each node's defaults are its package's config/<node>.yaml, which
equal its parameter dataclass's defaults, so no parameter file is needed.
"""
from __future__ import annotations

import os
import sys

from ssm_bringup import graph as graph_desc
from ssm_bringup.processes import executable_path

EXIT_BAD_INPUT = 2


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    nodes = {n.name: n for n in graph_desc.load_graph()}
    if not argv or argv[0] in ('-h', '--help'):
        print(__doc__.strip())
        print(f'\nnodes: {", ".join(nodes)}')
        return 0 if argv else EXIT_BAD_INPUT
    name, rest = argv[0], argv[1:]
    if name not in nodes:
        print(f'error: unknown node {name!r}; nodes are {", ".join(nodes)}', file=sys.stderr)
        return EXIT_BAD_INPUT
    exe = executable_path(nodes[name])
    sys.stdout.flush()
    os.execv(exe, [exe] + rest)  # the node's own process: signals and exit code are its own
    return 1  # not reached


if __name__ == '__main__':
    sys.exit(main())
