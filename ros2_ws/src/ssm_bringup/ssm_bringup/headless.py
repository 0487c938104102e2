"""The graph's cores in one Python loop, without ROS: same results as a lockstep run.

    python -m ssm_bringup.headless [--scenario high_speed] [--duration 5 | --laps 3] [--seed 3]
                                 [--param NODE.NAME=VALUE ...] [--json]

The plant (``ssm_vehicle_sim.core.plant.Plant``), renderer (``ssm_camera.core.render``),
controller (``ssm_controller.core.law.SsmController``) and mocap (``ssm_mocap.core``) are
stepped exactly as the nodes step them in lockstep:

* parameters are resolved the way the launcher resolves them (``ssm_bringup.scenario.check``
  over the graph nodes, with the same ``--duration`` / ``--laps`` / ``--seed`` overrides);
* state k is converted the way the plant node converts it (``yaw_to_quaternion``; twist in
  base_link), and read back the way the camera and mocap nodes read it
  (``ssm_common.planar.yaw_from_quaternion`` / ``body_to_course``);
* the command answering frame j goes through a ``CommandSchedule`` with the same latency,
  and the run ends at the same step as the plant node's ``_advance`` / ``_track_laps``.

So the odometry sequence (t, x, y, quaternion, twist) is bit-identical to the bag's
``/ssm/vehicle/odom`` for the same scenario and seed (tests/e2e/test_headless_equivalence.py).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass, field
from typing import Any

from ssm_camera.core import render_kernels
from ssm_camera.core.camera import CameraModel
from ssm_camera.core.render import Renderer
from ssm_common import jit
from ssm_common.planar import body_to_course, yaw_from_quaternion
from ssm_controller.core import stripe_kernel
from ssm_controller.core.geometry import Intrinsics
from ssm_controller.core.law import SsmController
from ssm_mocap.core import MocapEmulator
from ssm_bringup import scenario as scn
from ssm_bringup import graph as graph_desc
from ssm_vehicle_sim.core import step_kernel
from ssm_vehicle_sim.core.course import LapCounter
from ssm_vehicle_sim.core.plant import Command, Plant, PlantOutput, yaw_to_quaternion
from ssm_vehicle_sim.core.schedule import CommandSchedule

STEP_NS = 1_000_000

#: One odometry record as it appears in the bag: (t_ns, x, y, qx, qy, qz, qw, v_forward,
#: v_left, omega); the other Odometry fields are constant zeros in both.
OdomRow = tuple[int, float, float, float, float, float, float, float, float, float]


def resolve_params(scenario: str = 'high_speed', *, duration: float | None = None,
                   laps: int | None = None, seed: int | None = None,
                   params: list[str] | tuple[str, ...] = ()) -> dict[str, Any]:
    """``{node: params dataclass}`` exactly as ``./scripts/run`` would hand them to the nodes."""
    nodes = graph_desc.select(graph_desc.load_graph(), ['record'])
    sc = scn.load(scn.resolve(scenario))
    overrides = scn.run_overrides(nodes, params, duration=duration, laps=laps, seed=seed)
    overrides[graph_desc.PLANT].update(graph_desc.plant_wiring(nodes))
    return scn.check(sc, nodes, overrides, scn.node_defaults(nodes))


@dataclass
class HeadlessResult:
    """What a headless run produced."""

    odom: list[OdomRow] = field(default_factory=list)
    frames: int = 0
    commands: int = 0
    marker_samples: int = 0
    steps: int = 0
    wall_s: float = 0.0
    cpu_s: float = 0.0

    @property
    def sim_s(self) -> float:
        return (self.steps - 1) * STEP_NS / 1e9 if self.steps else 0.0

    @property
    def rtf(self) -> float:
        """Sim seconds per wall second."""
        return self.sim_s / self.wall_s if self.wall_s > 0 else 0.0


def load_compiled() -> bool:
    """Turn compiling on (``ssm_common.jit``; not with ``SSM_JIT=0``) and load the machine
    code of the plant's step, the renderer's passes and the detector's stripe pass now
    (about 0.5 s; 3 s if they must be compiled), so that no timed step pays for it."""
    if not jit.activate(default=True):
        return False
    for kernels in (step_kernel, render_kernels, stripe_kernel):
        kernels.warm_up()
    return True


class HeadlessLoop:
    """Plant -> camera -> controller -> (latency) -> plant, and plant -> mocap, in one loop."""

    def __init__(self, resolved: dict[str, Any], keep_odom: bool = True,
                 keep_poses: bool = False) -> None:
        # the hot loops as machine code (SSM_JIT=0: interpreted); the plant, renderer and
        # detector built below load it
        jit.activate(default=True)
        vp = resolved[graph_desc.PLANT]
        cp, kp, mp = resolved['camera'], resolved['controller'], resolved['mocap']
        self.vp = vp
        self.plant = Plant(vp)
        self.schedule = CommandSchedule(vp.sim.control_latency_steps)
        self.course = vp.course.build()
        self.laps = LapCounter(self.course)
        self.total_steps = int(round(vp.sim.duration * 1000)) if vp.sim.duration > 0 else 0
        model = CameraModel(cp)
        self.renderer = Renderer(cp.course.build(), model)
        self.controller = SsmController(kp)
        # the controller node gets camera_info (transient local) before the first frame
        k = model.intrinsics
        self.controller.set_intrinsics(Intrinsics.from_k(list(map(float, k.k_row_major())),
                                                         k.width, k.height))
        self.mocap = MocapEmulator(mp)
        self.keep_odom = keep_odom
        #: (t_ns, x, y, theta, arm, steer) per state when ``keep_poses`` (for the bench)
        self.poses: list[tuple[int, float, float, float, float, float]] | None = (
            [] if keep_poses else None)
        self.result = HeadlessResult()

    def _publish(self, out: PlantOutput) -> None:
        """What the plant node's ``_publish`` sends, and what each subscriber does with it."""
        t = out.t_ns
        qx, qy, qz, qw = yaw_to_quaternion(out.theta)
        px, py = out.x, out.y
        vf, vl, w = out.v_forward, out.v_left, out.omega
        r = self.result
        if self.keep_odom:
            r.odom.append((t, px, py, qx, qy, qz, qw, vf, vl, w))
        # camera node: odom + joint_states paired by stamp
        theta = yaw_from_quaternion(qx, qy, qz, qw)
        arm, steer = out.arm_angle, out.steer_angle
        if self.poses is not None:
            self.poses.append((t, px, py, theta, arm, steer))
        if all(map(math.isfinite, (px, py, theta, arm))):
            frame = self.renderer.render(px, py, theta, arm, stamp_ns=t)
            r.frames += 1
            # controller node: frame + joint_states paired by stamp
            c = self.controller.on_frame(t, frame, arm, steer).command
            # JointState.position holds doubles: the node's float() conversion
            cmd = Command(float(c.arm_target), float(c.steer_target), float(c.drive),
                          float(c.front_target))
            self.schedule.add(t // STEP_NS, cmd)
            r.commands += 1
        # mocap node
        vx, vy = body_to_course(theta, vf, vl)
        r.marker_samples += len(self.mocap.feed(t, px, py, theta, vx, vy, w))
        self._track_laps(out)

    def _track_laps(self, out: PlantOutput) -> None:
        c, s = math.cos(out.theta), math.sin(out.theta)
        lf = self.vp.vehicle.l_f
        laps = self.laps.update(self.course.progress(out.x + lf * c, out.y + lf * s))
        want = self.vp.sim.laps
        if want and laps >= want and not self.total_steps:
            self.total_steps = out.t_ns // STEP_NS + 1

    def run(self, max_steps: int | None = None) -> HeadlessResult:
        """Run to the end the plant node would reach (or ``max_steps`` states)."""
        plant, schedule = self.plant, self.schedule
        w0, c0 = time.perf_counter(), time.process_time()
        self._publish(plant.output())
        while True:
            k = plant.k
            if self.total_steps and k >= self.total_steps - 1:
                break
            if max_steps is not None and k + 1 >= max_steps:
                break
            if not schedule.ready(k):  # cannot happen: every frame is answered at once
                raise RuntimeError(f'no command for frame {k - schedule.latency}')
            plant.step(schedule.command_for_step(k))
            self._publish(plant.output())
        r = self.result
        r.wall_s, r.cpu_s = time.perf_counter() - w0, time.process_time() - c0
        r.steps = plant.k + 1
        return r


def run(scenario: str = 'high_speed', *, duration: float | None = None, laps: int | None = None,
        seed: int | None = None, params: list[str] | tuple[str, ...] = (),
        keep_odom: bool = True) -> HeadlessResult:
    """Resolve the parameters like the launcher and run the loop to the end."""
    resolved = resolve_params(scenario, duration=duration, laps=laps, seed=seed, params=params)
    sim = resolved[graph_desc.PLANT].sim
    if sim.duration <= 0 and sim.laps <= 0:
        raise ValueError('a headless run needs an end: give duration or laps')
    return HeadlessLoop(resolved, keep_odom=keep_odom).run()


def bag_odometry(bag_dir) -> list[OdomRow]:
    """The ``/ssm/vehicle/odom`` rows of a bag, in the headless loop's layout."""
    from ssm_bag.reader import open_bag
    rows = []
    for _log_t, m in open_bag(bag_dir).read('/ssm/vehicle/odom'):
        p, q, tw = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
        t = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
        rows.append((t, p.x, p.y, q.x, q.y, q.z, q.w, tw.linear.x, tw.linear.y, tw.angular.z))
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='python -m ssm_bringup.headless',
                                 description=__doc__.splitlines()[0])
    ap.add_argument('--scenario', default='high_speed')
    length = ap.add_mutually_exclusive_group()
    length.add_argument('--duration', type=float)
    length.add_argument('--laps', type=int)
    ap.add_argument('--seed', type=int)
    ap.add_argument('--param', action='append', default=[])
    ap.add_argument('--json', action='store_true', help='print the summary as one JSON line')
    args = ap.parse_args(argv)
    try:
        r = run(args.scenario, duration=args.duration, laps=args.laps, seed=args.seed,
                params=args.param, keep_odom=False)
    except (scn.ScenarioError, ValueError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    summary = {'steps': r.steps, 'sim_s': r.sim_s, 'wall_s': round(r.wall_s, 3),
               'cpu_s': round(r.cpu_s, 3), 'rtf': round(r.rtf, 3), 'frames': r.frames,
               'commands': r.commands, 'marker_samples': r.marker_samples}
    print(json.dumps(summary) if args.json else
          f'{r.steps} steps ({r.sim_s:.3f} s sim) in {r.wall_s:.2f} s wall: RTF {r.rtf:.2f} '
          f'(CPU {r.cpu_s:.2f} s), {r.frames} frames, {r.marker_samples} marker samples')
    return 0


if __name__ == '__main__':
    sys.exit(main())
