"""Node ``vehicle_sim``: the plant, and the only clock of the graph.

Thin by design: it declares the parameters of ``VehicleSimParams``, converts commands and
states to and from standard messages, and decides *when* the core steps:

* ``lockstep`` (default): step k is integrated only when the command answering frame
  ``k - d`` has arrived (``d`` = ``sim.control_latency_steps``) and every follower
  (recorder, mocap) reports progress within ``ros.follower_window_steps``; a run is
  therefore deterministic whatever the machine's speed. A wait longer than
  ``sim.lockstep_timeout`` ends the node with exit code 1 naming the missing topic.
* ``realtime``: paced by the wall clock; never waits; late commands are counted.

Published per step k (stamp ``t_k = k ms``): /clock, /ssm/vehicle/odom,
/ssm/vehicle/joint_states, /ssm/vehicle/tyre_state. See the README's topic table.
"""
from __future__ import annotations

import json
import math
import sys
import time
from typing import Callable

from nav_msgs.msg import Odometry
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from ssm_common import graph_guard, jit, named_values, odom_cdr, qos, raw_cdr, spin
from ssm_common.topics import JOINT_STATE_NAMES
from ssm_common.params import ParameterError
from ssm_common.ros_params import declare_params, watch_params
from ssm_vehicle_sim.core.control_stats import ControlStats
from ssm_vehicle_sim.core.errors import CommandError
from ssm_vehicle_sim.core.params import VehicleSimParams
from ssm_vehicle_sim.core.plant import Command, Plant, PlantOutput, yaw_to_quaternion
from ssm_vehicle_sim.core.schedule import CommandSchedule
from ssm_vehicle_sim.core.course import LapCounter
from ssm_vehicle_sim.core.gates import FollowerGate, StartGate

STEP_NS = 1_000_000
COMMAND_TOPIC = '/ssm/controller/command'
#: the plant's four 1 kHz outputs
CLOCK_TOPIC, ODOM_TOPIC = '/clock', '/ssm/vehicle/odom'
JOINTS_TOPIC, TYRES_TOPIC = '/ssm/vehicle/joint_states', '/ssm/vehicle/tyre_state'
#: the serialized messages the plant has in hand each step: its four outputs and its input
LOCAL_TOPICS = (CLOCK_TOPIC, ODOM_TOPIC, JOINTS_TOPIC, TYRES_TOPIC, COMMAND_TOPIC)
STATUS_CHANNELS = ('sim_time', 'lap', 'progress', 'speed', 'real_time_factor', 'late_commands',
                   'rejected_commands', 'friction_case')
STATUS_PERIOD_STEPS = 100  # 10 Hz of sim time
SIGNAL_DRAIN_S = 1.0  # stopped by a signal: longest wait for the followers to get the last step
STATS_PREFIX = 'run stats: '  # followed by one JSON object (see run_stats)
TYRE_CHANNELS = ('front_slip_angle', 'rear_slip_angle', 'front_lateral_force', 'rear_lateral_force',
                 'rear_friction_force', 'drive_force', 'front_axle_speed', 'rear_axle_speed',
                 'friction_case', 'drive_enabled', 'front_normal_load', 'rear_normal_load',
                 'front_friction_limit', 'rear_friction_limit')


def tyre_values(out: PlantOutput) -> tuple[float, ...]:
    """Values of ``TYRE_CHANNELS`` for one plant output."""
    return (out.front_slip, out.rear_slip, out.front_lateral_force, out.rear_lateral_force,
            out.rear_friction_force, out.drive_force, out.front_axle_speed, out.rear_axle_speed,
            float(out.friction_case), float(out.drive_enabled), out.front_normal_load,
            out.rear_normal_load, out.front_friction_limit, out.rear_friction_limit)


def command_from_cdr(data: bytes) -> tuple[int, Command]:
    """(stamp [ns], Command) of a serialized ``/ssm/controller/command`` JointState.

    Raises:
        CommandError: not a JointState, a joint is missing, or a value is not finite /
            out of range.
    """
    try:
        msg = raw_cdr.read_joint_state(data)
    except raw_cdr.CdrDecodeError as exc:
        raise CommandError(str(exc)) from None
    values = dict(zip(msg.name, msg.position))
    try:
        arm, steer, drive = values['camera_arm'], values['rear_steer'], values['rear_drive']
    except KeyError as exc:
        raise CommandError(f'command lacks joint {exc.args[0]!r}; expected camera_arm, rear_steer, '
                           f'rear_drive (and optionally front_steer) in name[] with their values '
                           f'in position[]') from None
    # front_steer is optional: commands recorded before the front servo existed steer only
    # the rear axle
    return msg.t_ns, Command(arm, steer, drive, values.get('front_steer', 0.0))



def run_end(duration_s: float, laps: int) -> str:
    """When a run ends, for the start-up line: '3 laps', '5000 steps (5.0 s)' or 'until stopped'."""
    ends = []
    if laps > 0:
        ends.append(f'{laps} lap{"s" if laps != 1 else ""}')
    if duration_s > 0:
        ends.append(f'{int(round(duration_s * 1000))} steps ({duration_s:g} s)')
    return ' or '.join(ends) if ends else 'until stopped'

class VehicleSimNode(Node):
    """ROS wrapper of ``ssm_vehicle_sim.core.plant.Plant``."""

    def __init__(self, context, stop: spin.StopFlag, **node_kwargs) -> None:
        super().__init__('vehicle_sim', context=context, **node_kwargs)
        # the hot loop compiled only with SSM_JIT=1: a run of a few laps pays more for numba's
        # start-up than it saves (ssm_common.jit)
        jit.activate(default=False)
        self.stop = stop
        self.params: VehicleSimParams = declare_params(self, VehicleSimParams)
        p = self.params
        self.plant = Plant(p)
        self.schedule = CommandSchedule(p.sim.control_latency_steps)
        self.lockstep = p.sim.clock_mode == 'lockstep'
        self.total_steps = int(round(p.sim.duration * 1000)) if p.sim.duration > 0 else 0
        self.rejected_commands = 0

        stream = qos.stream()
        self.pub_clock = self.create_publisher(Clock, CLOCK_TOPIC, stream)
        self.pub_odom = self.create_publisher(Odometry, ODOM_TOPIC, stream)
        self.pub_joints = self.create_publisher(JointState, JOINTS_TOPIC, stream)
        self.pub_tyres = self.create_publisher(JointState, TYRES_TOPIC, stream)
        self.pub_status = self.create_publisher(JointState, '/ssm/vehicle/status', qos.latched())
        # the 1 kHz inputs and outputs are serialized CDR (ssm_common.raw_cdr, odom_cdr): no
        # rclpy message conversion on the hot path
        self.create_subscription(JointState, COMMAND_TOPIC, self._on_command, stream, raw=True)
        self.followers = FollowerGate(p.ros.followers, p.sim.follower_window_steps * STEP_NS)
        for topic in p.ros.followers:
            self.create_subscription(Clock, topic, self._follower_callback(topic), qos.stream(100),
                                     raw=True)
        graph_guard.guard(self, (COMMAND_TOPIC, *p.ros.followers), stop.fail)
        self.start_gate = StartGate(p.ros.wait_for_nodes)
        watch_params(self, lambda: self.params, self._refuse_change)

        self._clock_cdr = raw_cdr.ClockWriter()  # not _clock: rclpy.Node owns that name
        self._odom = odom_cdr.OdomWriter('course', 'base_link')
        self._joints = raw_cdr.JointStateWriter(JOINT_STATE_NAMES, velocity=True)
        self._tyres = raw_cdr.JointStateWriter(TYRE_CHANNELS)
        self._status = named_values.make(STATUS_CHANNELS)
        self.course = p.course.build()
        self.laps = LapCounter(self.course)
        self._wall_start = 0.0
        self._stepping_wall: float | None = None  # realtime: wall time of the last step [s]

        #: topic -> where its messages go besides DDS (a recorder in this process): see
        #: ``hand_over``; each step's are handed over once the step's messages are published
        self._local: dict[str, Callable[[bytes], None]] = {}
        self._handover: list[tuple[Callable[[bytes], None], bytes]] = []
        self.started = False
        self.finished = False
        self.halted = False  # stopped by a signal: no more steps, the run is not complete
        self._last_progress_wall = self._created_wall = time.monotonic()
        self._rt_start_ns = 0
        self.rt_late_steps = 0
        self.rt_worst_lag_ns = 0
        self.rt_steps_over_2ms = 0
        self.control = ControlStats()
        self._rt_factor = p.sim.realtime_factor  # sim seconds per wall second
        self._start_timer = self.create_timer(0.02, self._try_start)
        self._watchdog = self.create_timer(0.25, self._check_stall)
        self._rt_timer = None
        self.get_logger().info(
            f'{p.sim.clock_mode} mode, latency {p.sim.control_latency_steps} step(s), '
            f'{run_end(p.sim.duration, p.sim.laps)}; '
            f'waiting for nodes {list(p.ros.wait_for_nodes)}')

    def _refuse_change(self, _new: VehicleSimParams) -> None:
        raise ParameterError('the plant\'s parameters are fixed for a run (course.tape_gaps is '
                             'dynamic on the camera, which draws the tape)')

    def hand_over(self, topic: str, sink: Callable[[bytes], None]) -> None:
        """Give ``sink`` every serialized message of ``topic`` (one of ``LOCAL_TOPICS``).

        For a recorder in this process (``ssm_bringup.compose``): it records the plant's
        outputs and the commands the plant receives without a DDS reader of its own. The
        messages of a step are handed over after all of them are published, so the camera
        and the controller start on the step before the recorder's work is done; every
        callback of the node hands over what it published before it returns.
        """
        if topic not in LOCAL_TOPICS:
            raise KeyError(f'{topic}: the plant hands over only {", ".join(LOCAL_TOPICS)}')
        self._local[topic] = sink

    def _hand_over(self) -> None:
        pending = self._handover
        if pending:
            self._handover = []
            for sink, data in pending:
                sink(data)

    # --- start-up ---------------------------------------------------------------------
    def _try_start(self) -> None:
        present = {name for name, _ns in self.get_node_names_and_namespaces()}
        if not self.start_gate.ready(present):
            waited = time.monotonic() - self._created_wall
            missing = ', '.join(self.start_gate.missing(present))
            hint = (f'nodes not seen: {missing} (seen: {", ".join(sorted(present)) or "none"}); are '
                    f'they running, in this ROS_DOMAIN_ID and discovery range? Started by hand, '
                    f'start them too (scripts/node NAME), or give the plant the list to wait for '
                    f'(-p "ros.wait_for_nodes:=[controller]"; every name must be a node)')
            if waited > self.params.ros.start_timeout:
                self._start_timer.cancel()
                self.stop.fail(f'graph incomplete after {waited:.1f} s (ros.start_timeout): {hint}')
            elif waited > 5.0:
                self.get_logger().warning(f'waiting for the graph: {hint}', throttle_duration_sec=5.0)
            return
        self._start_timer.cancel()
        self.started = True
        self._last_progress_wall = self._wall_start = time.monotonic()
        self.get_logger().info('graph ready: sim time starts')
        self._publish(self.plant.output())
        if self.lockstep:
            self._advance()
        else:
            self._hand_over()
            self._rt_start_ns = time.monotonic_ns()
            self._rt_timer = self.create_timer(0.001, self._realtime_tick)

    # --- inputs -----------------------------------------------------------------------
    def _on_command(self, data: bytes) -> None:
        sink = self._local.get(COMMAND_TOPIC)
        if sink is not None:
            self._handover.append((sink, data))
        try:
            self._take_command(data)
        finally:
            self._hand_over()

    def _take_command(self, data: bytes) -> None:
        try:
            t_ns, cmd = command_from_cdr(data)
            if t_ns % STEP_NS:
                raise CommandError(f'command stamp {t_ns} ns is not on the 1 ms frame grid')
            self.schedule.add(t_ns // STEP_NS, cmd)
        except CommandError as exc:
            self.rejected_commands += 1
            self.get_logger().warning(f'rejected command ({self.rejected_commands} so far): {exc}',
                                      throttle_duration_sec=1.0)
            return
        if self.lockstep and self.started:
            self._advance()

    def _follower_callback(self, topic: str):
        def on_progress(data: bytes) -> None:
            try:
                t_ns = raw_cdr.clock_ns(data)
            except raw_cdr.CdrDecodeError as exc:
                self.get_logger().warning(f'{topic}: {exc}', throttle_duration_sec=1.0)
                return
            self.followers.update(topic, t_ns)
            if self.lockstep and self.started:
                self._advance()
        return on_progress

    # --- stepping ---------------------------------------------------------------------
    def _advance(self) -> None:
        """Integrate as many steps as the commands and followers allow (lockstep)."""
        try:
            self._steps()
        finally:
            self._hand_over()

    def _steps(self) -> None:
        while not (self.finished or self.halted):
            k = self.plant.k
            if self.total_steps and k >= self.total_steps - 1:
                if self.schedule.has(self.total_steps - 1) and self.followers.reached(self.plant.t_ns):
                    self._finish()
                return
            if not self.schedule.ready(k) or not self.followers.allows(self.plant.t_ns):
                return
            self.plant.step(self.schedule.command_for_step(k))
            self.control.record(k, self.schedule.in_use)
            self._publish(self.plant.output())
            self._last_progress_wall = time.monotonic()

    def _realtime_tick(self) -> None:
        try:
            self._realtime_steps()
        finally:
            self._hand_over()

    def _realtime_steps(self) -> None:
        # the sim time due now [ns]: the wall time since the start times sim.realtime_factor
        now = int((time.monotonic_ns() - self._rt_start_ns) * self._rt_factor)
        due = now // STEP_NS
        budget = 50  # catch up at most 50 steps per tick, then yield to the executor
        while not (self.finished or self.halted) and self.plant.k < due and budget:
            k = self.plant.k
            if self.total_steps and k >= self.total_steps - 1:
                self._rt_timer.cancel()
                self._stepping_wall = time.monotonic() - self._wall_start
                self._drain_deadline = time.monotonic() + self.params.sim.lockstep_timeout
                self._drain_timer = self.create_timer(0.02, self._drain_tick)
                return
            if not self.schedule.ready(k):
                self.rt_late_steps += 1
            self.plant.step(self.schedule.command_for_step(k))
            self.control.record(k, self.schedule.in_use)
            lag = int((now - self.plant.t_ns) / self._rt_factor)  # behind the wall clock [ns]
            self.rt_worst_lag_ns = max(self.rt_worst_lag_ns, lag)
            if lag > 2 * STEP_NS:
                self.rt_steps_over_2ms += 1
            self._publish(self.plant.output())
            budget -= 1

    def _drain_tick(self) -> None:
        """Realtime end: wait (bounded) until the followers have everything, then finish."""
        if self.followers.reached(self.plant.t_ns) or time.monotonic() > self._drain_deadline:
            if not self.followers.reached(self.plant.t_ns):
                self.get_logger().warning('ending before every follower confirmed the last step: '
                                          + self.followers.describe_lag(self.plant.t_ns, drain=True))
            self._drain_timer.cancel()
            self._finish()

    def drain_after_signal(self, executor) -> None:
        """Stopped by a signal: step no more, and let the followers receive what was published.

        Without this the last state's messages can die with the process's writers while
        still in flight (a bag then holds /clock of the last step but not its odometry).
        Waits at most ``SIGNAL_DRAIN_S``; with no followers it returns at once.
        """
        self.halted = True
        deadline = time.monotonic() + SIGNAL_DRAIN_S
        while not self.followers.reached(self.plant.t_ns) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)

    def _finish(self) -> None:
        self.finished = True
        log = self.get_logger()
        log.info(f'finished at t = {self.plant.t_ns / 1e9:.3f} s after {self.plant.k + 1} steps')
        if not self.lockstep:
            log.info(f'realtime: {self.rt_late_steps} late commands, '
                     f'{self.rt_steps_over_2ms} steps > 2 ms behind, worst lag '
                     f'{self.rt_worst_lag_ns / 1e6:.2f} ms')
        log.info(STATS_PREFIX + json.dumps(self.run_stats()))
        self.stop.finish()

    def run_stats(self) -> dict:
        """Figures of the finished run (read by ``ssm_bench.bench`` from the node's log)."""
        wall = time.monotonic() - self._wall_start
        steps = self.plant.k + 1
        sim_s = self.plant.t_ns / 1e9
        return {'mode': self.params.sim.clock_mode, 'steps': steps, 'sim_s': sim_s,
                'wall_s': round(wall, 6), 'rtf': round(sim_s / wall, 4) if wall > 0 else 0.0,
                'late_steps': self.rt_late_steps, 'steps_over_2ms': self.rt_steps_over_2ms,
                'worst_lag_ms': round(self.rt_worst_lag_ns / 1e6, 3),
                'rejected_commands': self.rejected_commands,
                'realtime_factor': self._rt_factor if not self.lockstep else None,
                **self.control.summary(sim_s),
                'stepping_wall_s': (None if self._stepping_wall is None
                                    else round(self._stepping_wall, 6))}

    def close(self) -> None:
        """Called by ``spin.run`` after the spin loop: say where a stop left the run."""
        if not self.finished:
            self.get_logger().info(f'stopped at t = {self.plant.t_ns / 1e9:.3f} s after '
                                   f'{self.plant.k + 1} steps (run not complete)')

    def _check_stall(self) -> None:
        if not (self.started and self.lockstep) or self.finished or self.halted:
            return
        waited = time.monotonic() - self._last_progress_wall
        if waited < self.params.sim.lockstep_timeout:
            return
        k = self.plant.k
        end = self.total_steps and k >= self.total_steps - 1
        if end and not self.schedule.has(self.total_steps - 1):
            what = f'no command for the last frame {k} on {COMMAND_TOPIC}'
        elif end:
            what = self.followers.describe_lag(self.plant.t_ns, drain=True)
        elif not self.schedule.ready(k):
            what = (f'no command for frame {k - self.params.sim.control_latency_steps} on '
                    f'{COMMAND_TOPIC} (is the controller running and receiving /ssm/camera/image_raw?)')
        else:
            what = self.followers.describe_lag(self.plant.t_ns)
        self.stop.fail(f'lockstep stalled at t = {self.plant.t_ns / 1e9:.3f} s for {waited:.1f} s '
                       f'(sim.lockstep_timeout): {what}')

    # --- outputs ----------------------------------------------------------------------
    def _publish(self, out: PlantOutput) -> None:
        t = out.t_ns
        qx, qy, qz, qw = yaw_to_quaternion(out.theta)
        messages = ((self.pub_clock, CLOCK_TOPIC, self._clock_cdr.pack(t)),
                    (self.pub_odom, ODOM_TOPIC,
                     self._odom.pack(t, out.x, out.y, qx, qy, qz, qw, out.v_forward, out.v_left,
                                     out.omega)),
                    (self.pub_joints, JOINTS_TOPIC, self._joints.pack(
                        t, (out.arm_angle, out.steer_angle, out.front_steer_angle),
                        (out.arm_rate, out.steer_rate, out.front_steer_rate))),
                    (self.pub_tyres, TYRES_TOPIC,
                     self._tyres.pack(t, tyre_values(out))))
        local = self._local
        for pub, topic, data in messages:
            pub.publish(data)
            if local:
                sink = local.get(topic)
                if sink is not None:
                    self._handover.append((sink, data))
        if not all(map(math.isfinite, (out.x, out.y, out.theta))):
            self.stop.fail(f'state became non-finite at t = {t / 1e9:.3f} s')
        self._track_laps(out)

    def _track_laps(self, out: PlantOutput) -> None:
        """Lap counting on the front axle; publishes the 10 Hz status; ends after sim.laps."""
        c, s = math.cos(out.theta), math.sin(out.theta)
        lf = self.params.vehicle.l_f
        progress = self.course.progress(out.x + lf * c, out.y + lf * s)
        laps = self.laps.update(progress)
        want = self.params.sim.laps
        if want and laps >= want and not self.total_steps:
            self.total_steps = out.t_ns // STEP_NS + 1  # this state is the last one
        if out.t_ns % (STATUS_PERIOD_STEPS * STEP_NS) == 0:
            wall = time.monotonic() - self._wall_start
            rtf = out.t_ns / 1e9 / wall if wall > 0 else 0.0
            late = self.rt_late_steps if not self.lockstep else 0
            self.pub_status.publish(named_values.fill(self._status, out.t_ns, (
                out.t_ns / 1e9, laps, progress, math.hypot(out.vx, out.vy), rtf, late,
                self.rejected_commands, out.friction_case)))


def main(args=None) -> None:
    """Console script ``vehicle_sim``."""
    sys.exit(spin.run(VehicleSimNode, name='vehicle_sim', args=args, signal_exit=True,
                      executor=lambda node: node.params.ros.executor,
                      on_signal_stop=lambda executor, nodes: nodes[0].drain_after_signal(executor)))
