"""The messaging floor: the graph's five processes and topics with no computing at all.

``scripts/bench`` section ``floor``. Five processes play plant, camera, controller, mocap and
recorder with the real graph's topology, QoS (reliable, transient local, depth 1000), message
sizes and serialized-CDR publishing, the events executor, the 1-step control pipeline and
the followers' progress every 10 steps, but do nothing else (no physics, no rendering, no
detection, no bag). The lockstep rate they reach bounds what the real graph can reach on
the machine with rclpy + Fast DDS: whatever the nodes compute comes on top.

Per step k (stamp ``k`` ms): plant -> /clock, odom, joint_states, tyre_state; camera, on
odom + joint_states of k -> image (16 kB); controller, on image + joint_states -> command
(and a log every 10 frames); mocap, on odom -> markers at 240 Hz, progress every 10; recorder
takes all six 1 kHz streams and reports progress every 10. The plant steps k once command
k - 1 is there and both followers are within 25 steps (the graph's ``sim.follower_window_steps``).

    python -m ssm_bench.floor --steps 5000      # prints one JSON line of figures
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

PREFIX = '/ssm_floor'
STEPS_NS = 1_000_000
WINDOW = 25
PROGRESS_EVERY = 10
ROLES = ('camera', 'controller', 'mocap', 'recorder')
START_TIMEOUT_S = 30.0


def _qos():
    from ssm_common import qos
    return qos.stream()


class _Role:
    """One process of the floor graph (see module docstring)."""

    def __init__(self, role: str, steps: int) -> None:
        import rclpy
        from rclpy.experimental import EventsExecutor

        from ssm_common import raw_cdr
        self.cdr = raw_cdr
        self.role, self.steps = role, steps
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(f'floor_{role}', context=self.context)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.done = False
        self.cpu0: float | None = None
        getattr(self, f'_setup_{role}')()

    # --- helpers ----------------------------------------------------------------------
    def pub(self, kind: str, topic: str):
        return self.node.create_publisher(_msg_class(kind), f'{PREFIX}/{topic}', _qos())

    def sub(self, kind: str, topic: str, callback) -> None:
        self.node.create_subscription(_msg_class(kind), f'{PREFIX}/{topic}', callback, _qos(), raw=True)

    def started(self) -> None:
        if self.cpu0 is None:
            self.cpu0 = time.process_time()

    # --- roles ------------------------------------------------------------------------
    def _setup_plant(self) -> None:
        from ssm_common import odom_cdr
        c = self.cdr
        self.k, self.command, self.progress = 0, -1, {'mocap': -1, 'recorder': -1}
        self.p_clock, self.p_odom = self.pub('clock', 'clock'), self.pub('odom', 'odom')
        self.p_joints, self.p_tyres = self.pub('joints', 'joint_states'), self.pub('joints', 'tyre_state')
        self.w_clock, self.w_odom = c.ClockWriter(), odom_cdr.OdomWriter('course', 'base_link')
        self.w_joints = c.JointStateWriter(('camera_arm', 'rear_steer', 'front_steer'), velocity=True)
        self.w_tyres = c.JointStateWriter(tuple(f'channel_{i}' for i in range(10)))
        self.sub('joints', 'command', self._on_command)
        for who in self.progress:
            self.sub('clock', f'{who}_progress', self._progress_callback(who))

    def _on_command(self, data) -> None:
        self.command = self.cdr.clock_ns(data) // STEPS_NS
        self.advance()

    def _progress_callback(self, who: str):
        def on_progress(data) -> None:
            self.progress[who] = self.cdr.clock_ns(data) // STEPS_NS
            self.advance()
        return on_progress

    def advance(self) -> None:
        while not self.done:
            k = self.k
            if k >= self.steps:
                self.done = self.command >= self.steps - 1 and min(self.progress.values()) >= self.steps - 1
                return
            if self.command < k - 1 or min(self.progress.values()) < k - WINDOW:
                return
            t = k * STEPS_NS
            self.p_clock.publish(self.w_clock.pack(t))
            self.p_odom.publish(self.w_odom.pack(t, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.0))
            self.p_joints.publish(self.w_joints.pack(t, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
            self.p_tyres.publish(self.w_tyres.pack(t, (0.0,) * 10))
            self.k = k + 1

    def _paired(self, on_pair):
        """Callbacks ``(first, second)`` that call ``on_pair(t_ns)`` for equal stamps, as the
        camera and the controller pair their inputs (``ssm_common.pairing.StampPairer``)."""
        from ssm_common.pairing import StampPairer
        pairs: StampPairer[int, int] = StampPairer()

        def offer(add):
            def callback(data) -> None:
                self.started()
                t_ns = self.cdr.clock_ns(data)
                if add(t_ns, t_ns) is not None:  # (the pairer takes None for "no item")
                    on_pair(t_ns)
            return callback
        return offer(pairs.add_a), offer(pairs.add_b)

    def _setup_camera(self) -> None:
        p, w = self.pub('image', 'image_raw'), self.cdr.ImageWriter('camera', 128, 128, 'mono8')
        pixels = bytes(128 * 128)

        def on_pair(t: int) -> None:
            p.publish(w.pack(t, pixels))
            self.done = t // STEPS_NS >= self.steps - 1
        on_odom, on_joints = self._paired(on_pair)
        self.sub('odom', 'odom', on_odom)
        self.sub('joints', 'joint_states', on_joints)

    def _setup_controller(self) -> None:
        p_cmd, p_log = self.pub('joints', 'command'), self.pub('joints', 'log')
        w_cmd = self.cdr.JointStateWriter(('camera_arm', 'rear_steer', 'rear_drive', 'front_steer'))
        w_log = self.cdr.JointStateWriter(tuple(f'field_{i}' for i in range(20)))

        def on_pair(t: int) -> None:
            p_cmd.publish(w_cmd.pack(t, (0.0, 0.0, 1.0, 0.0)))
            if t % (10 * STEPS_NS) == 0:
                p_log.publish(w_log.pack(t, (0.0,) * 20))
            self.done = t // STEPS_NS >= self.steps - 1
        on_image, on_joints = self._paired(on_pair)
        self.sub('image', 'image_raw', on_image)
        self.sub('joints', 'joint_states', on_joints)

    def _setup_mocap(self) -> None:
        p_markers, p_progress = self.pub('poses', 'markers'), self.pub('clock', 'mocap_progress')
        w_markers, w_progress = self.cdr.PoseArrayWriter('mocap', 2), self.cdr.ClockWriter()
        state = {'sample': 0}

        def on_odom(data) -> None:
            self.started()
            t = self.cdr.clock_ns(data)
            while (state['sample'] * 1_000_000_000 + 120) // 240 <= t:
                p_markers.publish(w_markers.pack((state['sample'] * 1_000_000_000 + 120) // 240,
                                                 ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))))
                state['sample'] += 1
            k = t // STEPS_NS
            if k % PROGRESS_EVERY == 0 or k >= self.steps - 1:
                p_progress.publish(w_progress.pack(t))
            self.done = k >= self.steps - 1
        self.sub('odom', 'odom', on_odom)

    def _setup_recorder(self) -> None:
        p, w = self.pub('clock', 'recorder_progress'), self.cdr.ClockWriter()
        streams = {'clock': 'clock', 'odom': 'odom', 'joint_states': 'joints', 'tyre_state': 'joints',
                   'image_raw': 'image', 'command': 'joints'}
        latest = dict.fromkeys(streams, -1)
        state = {'reported': -1}

        def callback(topic: str):
            def on_message(data) -> None:
                self.started()
                latest[topic] = self.cdr.clock_ns(data)
                low = min(latest.values())
                k = low // STEPS_NS
                if low > state['reported'] and (k % PROGRESS_EVERY == 0 or k >= self.steps - 1):
                    state['reported'] = low
                    p.publish(w.pack(low))
                self.done = k >= self.steps - 1
            return on_message
        for topic, kind in streams.items():
            self.sub(kind, topic, callback(topic))

    # --- running ----------------------------------------------------------------------
    def wait_for_graph(self) -> None:
        """Plant only: until every reader of the floor graph is matched."""
        need = {'odom': 3, 'joint_states': 3, 'clock': 1, 'tyre_state': 1}
        deadline = time.monotonic() + START_TIMEOUT_S
        while any(self.node.count_subscribers(f'{PREFIX}/{t}') < n for t, n in need.items()) or \
                self.node.count_publishers(f'{PREFIX}/command') < 1:
            if time.monotonic() > deadline:
                raise RuntimeError(f'floor graph incomplete after {START_TIMEOUT_S} s')
            self.executor.spin_once(timeout_sec=0.05)
        time.sleep(0.5)  # let discovery settle (matching on both sides)

    def spin(self, timeout_s: float) -> dict:
        deadline = time.monotonic() + timeout_s
        wall0 = time.perf_counter()
        if self.role == 'plant':
            self.wait_for_graph()
            wall0 = time.perf_counter()
            self.started()
            self.advance()
        while not self.done and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.1)
        wall = time.perf_counter() - wall0
        cpu = time.process_time() - (self.cpu0 if self.cpu0 is not None else time.process_time())
        result = {'role': self.role, 'done': self.done, 'cpu_s': round(cpu, 4)}
        if self.role == 'plant':
            result['wall_s'] = round(wall, 4)
        # stay a moment so that the last messages reach everyone before the writers go
        end = time.monotonic() + 0.3
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)
        self.node.destroy_node()
        self.context.try_shutdown()
        return result


def _msg_class(kind: str):
    from geometry_msgs.msg import PoseArray
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Image, JointState
    return {'clock': Clock, 'odom': Odometry, 'joints': JointState, 'image': Image,
            'poses': PoseArray}[kind]


def floor_figures(steps: int, timeout_s: float = 120.0) -> dict:
    """Run the five floor processes for ``steps`` lockstep steps; figures of the run.

    Returns ``steps_per_s`` (the plant's lockstep rate = the RTF bound), ``rtf_bound``
    (same, as sim s per wall s), ``cpu_us_per_step.<role>`` and ``cpu_per_sim_s`` (all five).

    Raises:
        RuntimeError: a process failed or did not finish within ``timeout_s``.
    """
    cmd = [sys.executable, '-m', 'ssm_bench.floor', '--steps', str(steps),
           '--timeout', str(timeout_s)]
    children = [subprocess.Popen(cmd + ['--role', r], stdout=subprocess.PIPE, text=True) for r in ROLES]
    plant = subprocess.Popen(cmd + ['--role', 'plant'], stdout=subprocess.PIPE, text=True)
    results = []
    try:
        for p in [plant] + children:
            out, _ = p.communicate(timeout=timeout_s + START_TIMEOUT_S + 10)
            if p.returncode != 0 or not out.strip():
                raise RuntimeError(f'floor process {p.args[-1]} exited {p.returncode}')
            results.append(json.loads(out.strip().splitlines()[-1]))
    finally:
        for p in [plant] + children:
            if p.poll() is None:
                p.kill()
                p.wait()
    if not all(r['done'] for r in results):
        raise RuntimeError(f'floor run did not finish: {results}')
    by_role = {r['role']: r for r in results}
    wall = by_role['plant']['wall_s']
    figures = {'steps_per_s': round(steps / wall, 1), 'rtf_bound': round(steps / wall / 1000, 3)}
    for role, r in by_role.items():
        figures[f'cpu_us_per_step.{role}'] = round(r['cpu_s'] / steps * 1e6, 1)
    figures['cpu_per_sim_s'] = round(sum(r['cpu_s'] for r in results) / (steps / 1000), 3)
    return figures


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='python -m ssm_bench.floor', description=__doc__.split('\n')[0])
    ap.add_argument('--steps', type=int, default=5000, help='lockstep steps (1 ms of sim time each)')
    ap.add_argument('--timeout', type=float, default=120.0, help='give up after this many seconds')
    ap.add_argument('--role', choices=('plant',) + ROLES, help='(internal) run one process of the graph')
    args = ap.parse_args(argv)
    if args.steps < 10:
        ap.error(f'--steps must be at least 10, got {args.steps}')
    if args.role:
        print(json.dumps(_Role(args.role, args.steps).spin(args.timeout)), flush=True)
        return 0
    print(json.dumps(floor_figures(args.steps, args.timeout)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
