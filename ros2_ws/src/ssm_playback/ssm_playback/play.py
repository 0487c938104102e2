"""``scripts/bag play BAG``: put a recorded bag back onto live topics, like ``ros2 bag play``.

    scripts/bag play runs/latest                       # paced by recorded time, x1
    scripts/bag play runs/latest --rate 2 --clock      # twice as fast, /clock of the bag time
    scripts/bag play runs/latest --lockstep            # as fast as the slowest subscriber takes
    scripts/bag play runs/latest --topics /ssm/camera/image_raw --remap /ssm/camera/image_raw:=/img

Every message is published as its recorded CDR bytes with the topic's QoS (``player``).
Space pauses and resumes when stdin is a terminal. At the end it waits (``--wait-for-all-acked``)
until every reliable subscriber acknowledged the last messages, so a slow subscriber gets
them although the player exits. Exit codes: 0 played to the end, 1 the
subscribers asked for with ``--wait-for-subscribers`` did not come, 2 bad input (a damaged
bag: the line names ``scripts/bag repair``; an unknown topic; a bad option), 130 / 143
stopped by SIGINT / SIGTERM (what was published stays published).
"""
from __future__ import annotations

import argparse
import os
import select
import signal
import sys
import threading
import time
from pathlib import Path

from ssm_bag import BagError, bag_dir_of, open_bag
from ssm_playback.pacing import Pacer
from ssm_playback.player import (LOCKSTEP_WINDOW_MAX_NS, LOCKSTEP_WINDOW_NS, Player,
                                 use_lockstep_profile)
from ssm_playback.stream import PlaybackError, ReadAhead, messages, parse_remaps, plan_topics

EXIT_OK, EXIT_NO_SUBSCRIBERS, EXIT_BAD_INPUT = 0, 1, 2
WAIT_FOR_SUBSCRIBERS_S = 60.0
#: default of --wait-for-all-acked [ms]: longer than Fast DDS's 3 s heartbeat period
WAIT_FOR_ALL_ACKED_MS = 5000.0
PROGRESS_LOG_PERIOD_S = 5.0  # a plain progress line this often when stderr is not a terminal


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog='scripts/bag play', description=__doc__.split('\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('bag', type=Path, help='bag directory (or a run folder holding bag/)')
    ap.add_argument('--rate', type=float, default=1.0, help='bag seconds per wall second (default 1)')
    ap.add_argument('--lockstep', action='store_true',
                    help='no pacing: publish as fast as the slowest reliable subscriber '
                         'acknowledges, nothing overwritten (--rate is ignored)')
    ap.add_argument('--lockstep-window', type=float, default=LOCKSTEP_WINDOW_NS / 1e6,
                    metavar='MS',
                    help='with --lockstep: bag time published between two waits for the '
                         f'acknowledgements [ms] (default {LOCKSTEP_WINDOW_NS / 1e6:g}; at most '
                         f'{LOCKSTEP_WINDOW_MAX_NS / 1e6:g}). Each wait costs ~5 ms, so W ms plays '
                         'at most W/5 x real time; every subscriber queue must hold a burst of W '
                         'messages per 1 kHz topic (the graph\'s nodes: depth 1000)')
    ap.add_argument('--clock', nargs='?', type=float, const=1000.0, default=None, metavar='HZ',
                    help='publish rosgraph_msgs/Clock of the bag time every 1/HZ s of it '
                         '(default 1000 Hz: the recorded sim clock); a recorded /clock is skipped')
    ap.add_argument('--start-offset', type=float, default=0.0, metavar='S',
                    help='start S seconds into the bag (latched topics get their last message before)')
    ap.add_argument('--loop', action='store_true', help='play again from the start, until stopped')
    ap.add_argument('--topics', nargs='+', default=[], metavar='T', help='play only these topics')
    ap.add_argument('--exclude', nargs='+', default=[], metavar='T', help='do not play these topics')
    ap.add_argument('--remap', action='append', default=[], metavar='FROM:=TO',
                    help='publish topic FROM on TO, repeatable')
    ap.add_argument('--start-paused', action='store_true',
                    help='start paused (space on the terminal resumes)')
    ap.add_argument('--read-ahead', type=int, default=1000, metavar='N',
                    help='messages read from the bag ahead of publishing (default 1000)')
    ap.add_argument('--wait-for-subscribers', type=int, default=0, metavar='N',
                    help=f'before playing, wait up to {WAIT_FOR_SUBSCRIBERS_S:.0f} s until every '
                         'topic has N subscribers')
    ap.add_argument('--wait-for-all-acked', type=float, default=WAIT_FOR_ALL_ACKED_MS,
                    metavar='MS',
                    help='after the last message, wait up to MS ms until every reliable '
                         'subscriber acknowledged everything, so a slow one still gets the tail '
                         f'(as ros2 bag play\'s option of that name; 0: wait forever; default '
                         f'{WAIT_FOR_ALL_ACKED_MS:g}, where rosbag2 does not wait)')
    ap.add_argument('--quiet', action='store_true', help='no progress line')
    return ap.parse_args(argv)


class Progress:
    """One line on stderr: updated in place on a terminal, every 5 s in a log file."""

    def __init__(self, quiet: bool, t0_ns: int, t1_ns: int) -> None:
        self.quiet, self.tty = quiet, sys.stderr.isatty()
        self.t0, self.t1 = t0_ns, t1_ns
        self._next = 0.0
        self._line = ''

    def update(self, t_ns: int, count: int, wall: float, paused: bool, force: bool = False) -> None:
        if self.quiet:
            return
        period = 0.1 if self.tty else PROGRESS_LOG_PERIOD_S
        if wall < self._next and not force:
            return
        self._next = wall + period
        span = max(1, self.t1 - self.t0)
        rtf = (t_ns - self.t0) * 1e-9 / wall if wall > 0 else 0.0
        self._line = (f'[{"PAUSED " if paused else "playing"}] bag {t_ns * 1e-9:8.3f} s of '
                      f'{self.t1 * 1e-9:.3f} s ({100 * (t_ns - self.t0) / span:3.0f} %) | '
                      f'{count} msgs | x{rtf:4.2f} real time')
        print(('\r' + self._line) if self.tty else self._line, end='' if self.tty else '\n',
              file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.tty and self._line and not self.quiet:
            print(file=sys.stderr)


class Keyboard:
    """Space toggles pause while stdin is a terminal (cbreak mode, restored on ``close``)."""

    def __init__(self, pacer: Pacer, stop: threading.Event) -> None:
        self._saved = None
        if not sys.stdin.isatty():
            return
        import termios
        import tty
        self._fd = sys.stdin.fileno()
        self._saved = termios.tcgetattr(self._fd)
        tty.setcbreak(self._fd)
        print('space: pause / resume, Ctrl-C: stop', file=sys.stderr)
        threading.Thread(target=self._run, args=(pacer, stop), daemon=True).start()

    def _run(self, pacer: Pacer, stop: threading.Event) -> None:
        while not stop.is_set():
            ready, _, _ = select.select([self._fd], [], [], 0.1)
            if ready and os.read(self._fd, 1) == b' ':
                pacer.toggle()

    def close(self) -> None:
        if self._saved is not None:
            import termios
            termios.tcsetattr(self._fd, termios.TCSADRAIN, self._saved)


def play(bag, player: Player, topics, args: argparse.Namespace, pacer: Pacer,
         stop: threading.Event, progress: Progress) -> tuple[int, int, float]:
    """Publish the stream (once, or until stopped with ``--loop``).

    Returns (messages published, bag time reached [ns], wall seconds).
    """
    md = bag.metadata
    first = md['starting_time']['nanoseconds_since_epoch']
    last = first + md['duration']['nanoseconds']
    start = first + round(args.start_offset * 1e9)
    period = round(1e9 / args.clock) if args.clock else 0
    window_ns = round(args.lockstep_window * 1e6)
    count, t_now, wall0 = 0, start, time.monotonic()
    while not stop.is_set():
        reader = ReadAhead(messages(bag, topics, start, last, period), args.read_ahead)
        pacer.anchor(start)
        settled_at = start
        try:
            for t_ns, index, data in reader:
                if args.lockstep:
                    while pacer.paused and not stop.is_set():
                        pacer.wait_until_due(t_ns, stop)
                    if t_ns - settled_at >= window_ns:
                        if not player.settle(stop):
                            break
                        settled_at = t_ns
                elif not pacer.wait_until_due(t_ns, stop):
                    break
                if stop.is_set():
                    break
                player.publish(index, t_ns, data)
                count, t_now = count + 1, t_ns
                progress.update(t_now, count, time.monotonic() - wall0, pacer.paused)
        finally:
            reader.close()
        if args.lockstep:
            player.settle(stop)  # the last window, before the process may end
        if not args.loop:
            break
    progress.update(t_now, count, time.monotonic() - wall0, pacer.paused, force=True)
    return count, t_now, time.monotonic() - wall0


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``scripts/bag play``."""
    args = parse_args(argv)
    try:
        if not args.rate > 0:
            raise PlaybackError(f'--rate {args.rate}: must be > 0 (bag seconds per wall second)')
        if args.clock is not None and not 0 < args.clock <= 1e6:
            raise PlaybackError(f'--clock {args.clock}: must be in (0, 1e6] Hz')
        if args.start_offset < 0:
            raise PlaybackError(f'--start-offset {args.start_offset}: must be >= 0 s')
        if not 0 < args.lockstep_window * 1e6 <= LOCKSTEP_WINDOW_MAX_NS:
            raise PlaybackError(f'--lockstep-window {args.lockstep_window}: must be in (0, '
                                f'{LOCKSTEP_WINDOW_MAX_NS / 1e6:g}] ms (the player keeps '
                                'the last 1000 messages of each topic)')
        if args.wait_for_all_acked < 0:
            raise PlaybackError(f'--wait-for-all-acked {args.wait_for_all_acked}: must be >= 0 '
                                'ms (0: wait until every subscriber acknowledged)')
        if args.read_ahead < 1:
            raise PlaybackError(f'--read-ahead {args.read_ahead}: must be at least 1 message')
        bag = open_bag(bag_dir_of(args.bag))
        topics = plan_topics(bag.topics(), only=args.topics, exclude=args.exclude,
                             remap=parse_remaps(args.remap), clock=args.clock is not None)
        duration = bag.metadata['duration']['nanoseconds'] * 1e-9
        if args.start_offset > duration:
            raise PlaybackError(f'--start-offset {args.start_offset}: the bag lasts only '
                                f'{duration:.3f} s')
    except (BagError, PlaybackError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return EXIT_BAD_INPUT

    if args.lockstep:
        use_lockstep_profile()
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    stop = threading.Event()
    signals: list[int] = []

    def on_signal(signum, _frame):
        signals.append(signum)
        stop.set()

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    pacer = Pacer(None if args.lockstep else args.rate)
    keyboard = None
    player = Player(context, topics)
    md = bag.metadata
    first = md['starting_time']['nanoseconds_since_epoch']
    progress = Progress(args.quiet, first, first + md['duration']['nanoseconds'])
    try:
        if args.wait_for_subscribers > 0:
            short = player.wait_for_subscribers(args.wait_for_subscribers,
                                                WAIT_FOR_SUBSCRIBERS_S, stop)
            if short and not stop.is_set():
                print(f'error: after {WAIT_FOR_SUBSCRIBERS_S:.0f} s fewer than '
                      f'{args.wait_for_subscribers} subscribers on {", ".join(short)}; nothing '
                      f'played', file=sys.stderr)
                return EXIT_NO_SUBSCRIBERS
        keyboard = Keyboard(pacer, stop)
        if args.start_paused:
            pacer.pause()
        count, t_ns, wall = play(bag, player, topics, args, pacer, stop, progress)
        if not stop.is_set():
            timeout = args.wait_for_all_acked * 1e-3 or None
            unacked = player.wait_for_all_acked(timeout, stop)
            if unacked and not stop.is_set():
                progress.close()
                print(f'warning: after {args.wait_for_all_acked:g} ms a subscriber has not yet '
                      f'acknowledged the last messages of {", ".join(unacked)} (they may be '
                      f'lost to it); give a longer --wait-for-all-acked', file=sys.stderr)
    except BagError as exc:  # a chunk that cannot be decoded, met while playing
        progress.close()
        print(f'error: {exc}', file=sys.stderr)
        return EXIT_BAD_INPUT
    finally:
        if keyboard is not None:
            keyboard.close()
        player.close()
        rclpy.try_shutdown(context=context)
        for s, h in old.items():
            signal.signal(s, h)
    progress.close()
    played = (t_ns - first - round(args.start_offset * 1e9)) * 1e-9
    print(f'played {count} messages on {len(topics)} topics: {played:.3f} s of bag time in '
          f'{wall:.2f} s ({played / wall if wall > 0 else 0.0:.2f}x real time)'
          + (f'; stopped by {signal.Signals(signals[0]).name}' if signals else ''))
    return 128 + signals[0] if signals else EXIT_OK


if __name__ == '__main__':
    from ssm_common.cli_exit import run_main
    sys.exit(run_main(main))
