"""What an rclpy subscriber process spends per message, by executor (issue 17, recording).

A publisher process sends the recorder's six 1 kHz streams (the graph's QoS and message
sizes, serialized, in three bursts per millisecond as a lockstep step does: plant, camera,
controller) for ``--steps`` ms; a subscriber process takes them with raw subscriptions and
does nothing with them. The subscriber's process CPU (all threads, from its first message to
its last) per message, for each ``--mode``:

* ``events``, ``single_threaded``: rclpy's executors, one callback per message;
* ``batch``: ``ssm_common.batch_executor.BatchExecutor`` (the recorder's default);
* ``none``: the subscriptions exist but nobody takes (what Fast DDS alone spends receiving).

    python -m ssm_bench.take --steps 5000 --mode events --mode batch --mode none
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

PREFIX = '/ssm_take'
STREAMS = (('clock', 'clock', 12), ('odom', 'odom', 700), ('joint_states', 'joints', 200),
           ('tyre_state', 'joints', 300), ('image_raw', 'image', 16_500),
           ('command', 'joints', 150))
BURST_ENDS = ('tyre_state', 'image_raw')  # a pause after these: camera, then controller
MODES = ('events', 'single_threaded', 'batch', 'none')


def _classes():
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Image, JointState
    return {'clock': Clock, 'odom': Odometry, 'joints': JointState, 'image': Image}


def _publish(steps: int) -> None:
    import rclpy
    from ssm_common import qos, raw_cdr
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node('take_pub', context=ctx)
    cls = _classes()
    pubs = [(name, node.create_publisher(cls[kind], f'{PREFIX}/{name}', qos.stream()), size)
            for name, kind, size in STREAMS]
    deadline = time.monotonic() + 30
    while any(p.get_subscription_count() < 1 for _, p, _ in pubs):
        if time.monotonic() > deadline:
            raise SystemExit('take: no subscriber after 30 s')
        time.sleep(0.05)
    time.sleep(1.0)
    t0 = time.monotonic()
    for k in range(steps):
        for name, pub, size in pubs:
            buf = bytearray(size)
            buf[:4] = raw_cdr.ENCAP_LE
            buf[4:12] = raw_cdr.ClockWriter().pack(k * 1_000_000)[4:12]
            pub.publish(bytes(buf))
            if name in BURST_ENDS:
                pause = time.perf_counter() + 0.00015
                while time.perf_counter() < pause:
                    pass
        ahead = t0 + (k + 1) * 0.001 - time.monotonic()
        if ahead > 0:
            time.sleep(ahead)
    time.sleep(2.0)  # the subscriber takes the last messages before the writers go
    node.destroy_node()
    ctx.try_shutdown()


def _subscribe(mode: str, steps: int) -> dict:
    import rclpy
    from ssm_common import qos, spin
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node('take_sub', context=ctx)
    count = [0]
    first: list[float] = []

    def on_message(_data) -> None:
        if not first:
            first.append(time.process_time())
        count[0] += 1
    cls = _classes()
    for name, kind, _ in STREAMS:
        node.create_subscription(cls[kind], f'{PREFIX}/{name}', on_message, qos.stream(), raw=True)
    total = steps * len(STREAMS)
    if mode == 'none':
        time.sleep(3.0)  # the publisher waits 1 s after matching, then sends
        c0 = time.process_time()
        time.sleep(steps / 1000)
        cpu, taken = time.process_time() - c0, total
    else:
        ex = spin.make_executor('batch' if mode == 'batch' else mode, ctx)
        ex.add_node(node)
        deadline = time.monotonic() + 60 + steps / 100
        while count[0] < total and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.1)
        cpu, taken = time.process_time() - first[0], count[0]
        ex.shutdown()
    node.destroy_node()
    ctx.try_shutdown()
    return {'mode': mode, 'messages': taken, 'expected': total, 'cpu_s': round(cpu, 3),
            'cpu_us_per_msg': round(cpu / taken * 1e6, 1) if taken else -1.0}


def take_figures(mode: str, steps: int) -> dict:
    """Run the publisher and a ``mode`` subscriber; the subscriber's figures."""
    cmd = [sys.executable, '-m', 'ssm_bench.take', '--steps', str(steps)]
    sub = subprocess.Popen(cmd + ['--role', 'sub', '--mode', mode], stdout=subprocess.PIPE,
                           text=True)
    pub = subprocess.Popen(cmd + ['--role', 'pub'], stdout=subprocess.DEVNULL)
    try:
        out, _ = sub.communicate(timeout=120 + steps / 50)
        pub.wait(timeout=30)
    finally:
        for p in (sub, pub):
            if p.poll() is None:
                p.kill()
                p.wait()
    if sub.returncode != 0 or not out.strip():
        raise RuntimeError(f'take subscriber ({mode}) exited {sub.returncode}')
    return json.loads(out.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--steps', type=int, default=5000, help='1 kHz steps to send')
    ap.add_argument('--mode', action='append', choices=MODES,
                    help='subscriber executor (repeatable; default batch and events)')
    ap.add_argument('--role', choices=('pub', 'sub'), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.role == 'pub':
        _publish(args.steps)
        return 0
    if args.role == 'sub':
        print(json.dumps(_subscribe((args.mode or ['batch'])[0], args.steps)), flush=True)
        return 0
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    for mode in args.mode or ['batch', 'events']:
        print(json.dumps(take_figures(mode, args.steps)), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
