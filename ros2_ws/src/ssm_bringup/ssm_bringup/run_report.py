"""What ``./scripts/run`` prints while and after a run: the progress line fed by the plant's
status topic, the summary lines every complete run ends with, and the warning of a realtime
run that fell behind the wall clock. (Split out of ``launcher``, which starts and stops.)"""
from __future__ import annotations

import sys
from pathlib import Path

#: wall seconds between progress lines when stderr is not a terminal (a log file)
PROGRESS_LOG_PERIOD_S = 5.0


class Progress:
    """Progress fed by /ssm/vehicle/status (10 Hz): one line updated in place on a terminal,
    a plain line every ``PROGRESS_LOG_PERIOD_S`` otherwise."""

    def __init__(self, quiet: bool, domain: int) -> None:
        self.quiet = quiet
        self.domain = domain
        self.tty = sys.stderr.isatty()
        self._next_line_s = 0.0
        self._line = self._printed = ''  # the newest progress line, the last one printed
        self.last: dict[str, float] = {}
        self._node = None
        self._ctx = None

    def start(self) -> None:
        import rclpy
        from sensor_msgs.msg import JointState

        from ssm_common import named_values, qos
        self._ctx = rclpy.Context()
        rclpy.init(context=self._ctx, domain_id=self.domain)
        self._node = rclpy.create_node('ssm_launcher', context=self._ctx)

        def on_status(msg):
            self.last = named_values.read(msg)
        self._node.create_subscription(JointState, '/ssm/vehicle/status', on_status, qos.latched())
        from rclpy.executors import SingleThreadedExecutor
        self._ex = SingleThreadedExecutor(context=self._ctx)
        self._ex.add_node(self._node)

    def poll(self, wall_elapsed: float) -> None:
        if self._node is None:
            return
        self._ex.spin_once(timeout_sec=0.05)
        if self.quiet or not self.last:
            return
        s = self.last
        line = (f'sim {s.get("sim_time", 0.0):7.3f} s | RTF {s.get("real_time_factor", 0.0):4.2f} | '
                f'lap {int(s.get("lap", 0)) + 1} | {s.get("speed", 0.0):4.2f} m/s | wall {wall_elapsed:6.1f} s ')
        if self.tty:
            print('\r' + line, end='', file=sys.stderr, flush=True)
        elif wall_elapsed >= self._next_line_s:  # a log file: one plain line every 5 s
            self._next_line_s = wall_elapsed + PROGRESS_LOG_PERIOD_S
            print(line.rstrip(), file=sys.stderr, flush=True)
            self._printed = line
        self._line = line

    def close(self) -> None:
        if self._node is not None:
            import rclpy
            self._node.destroy_node()
            rclpy.try_shutdown(context=self._ctx)
        if not self.quiet and self.last and self.tty:
            print(file=sys.stderr)
        elif not self.quiet and self._line and self._line != self._printed:
            print(self._line.rstrip(), file=sys.stderr, flush=True)  # the final state


def end_summary(stats: dict | None, out: Path, analysed: bool) -> list[str]:
    """The lines every complete run ends with: the run's pace and, in realtime, how well the
    control loop kept up (the analysis, when there is one, has printed the rest)."""
    lines = []
    if stats:
        lines.append(f'run:     sim {stats["sim_s"]:.3f} s in {stats["wall_s"]:.1f} s wall '
                     f'(RTF {stats["rtf"]:.2f}, {stats["mode"]}'
                     + (f' x{stats["realtime_factor"]:g}' if stats.get('realtime_factor') else '')
                     + ')')
    if stats and stats.get('mode') == 'realtime' and stats.get('command_age_p50_ms') is not None:
        lines.append(f'control: {stats["control_rate_hz"]:.0f} Hz effective, command age p50/p99/max '
                     f'{stats["command_age_p50_ms"]:.0f}/{stats["command_age_p99_ms"]:.0f}/'
                     f'{stats["command_age_max_ms"]:.0f} ms, {stats["frames_skipped"]} frames '
                     f'skipped, {stats["late_steps"]} steps without their own command')
    if not analysed:
        lines.append(f'outputs: {out} (run.json, logs/' + (', bag/' if (out / 'bag').is_dir() else '')
                     + ')')
    return lines


#: share of steps more than 2 ms behind the wall clock above which a realtime run is flagged
REALTIME_LATE_WARN = 0.01


def realtime_warning(stats: dict | None) -> str | None:
    """A warning when a realtime run fell behind the wall clock on more than 1 % of its steps.

    Then the commands reached the plant late, so the run shows this machine's load, not the
    model (the car may even lose the tape); lockstep, the default, has no such effect.
    """
    if not stats or stats.get('mode') != 'realtime' or not stats.get('steps'):
        return None
    steps, behind, late = stats['steps'], stats['steps_over_2ms'], stats['late_steps']
    if behind <= REALTIME_LATE_WARN * steps:
        return None
    return (f'warning: realtime run fell behind the wall clock: {behind} of {steps} steps more than '
            f'2 ms behind ({100 * behind / steps:.1f} %), {late} late commands, worst lag '
            f'{stats["worst_lag_ms"]:.1f} ms; the results show this machine\'s load, not the '
            f'model: run in lockstep (without --realtime) for them')
