"""``scripts/bag``: inspect, check and repair ssm-sim bags.

    scripts/bag info BAG      topics, types, counts, time span (and the recording report)
    scripts/bag check BAG     verify the file and the stamp grid of every topic; exit 1 if not clean
    scripts/bag repair BAG    recover a truncated bag (see ssm_bag.repair); --json for the report
    scripts/bag play BAG      publish it on live topics (ssm_playback.play: the shim dispatches it)
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ssm_bag.reader import bag_dir_of, open_bag
from ssm_bag.writer import REPORT_NAME
from ssm_bag.errors import BagError
from ssm_bag.gaps import check_stamps
from ssm_bag.repair import repair
from ssm_common.topics import MOCAP_RATE_HZ, NS_PER_S, TOPICS, expected_count, spec_for


def cmd_info(args: argparse.Namespace) -> int:
    """Print what is in the bag."""
    b = open_bag(bag_dir_of(args.bag))
    md = b.metadata
    start = md['starting_time']['nanoseconds_since_epoch']
    dur = md['duration']['nanoseconds']
    print(f'bag:       {b.path}\nfile:      {b.mcap_path.name} '
          f'({b.mcap_path.stat().st_size / 1e6:.1f} MB)\nstorage:   {md["storage_identifier"]}, '
          f'rosbag2 metadata version {md["version"]}\nsim time:  {start / 1e9:.3f} s .. '
          f'{(start + dur) / 1e9:.3f} s\nmessages:  {md["message_count"]}')
    if b.custom_data:
        print('custom:    ' + ', '.join(f'{k}={v}' for k, v in b.custom_data.items()))
    counts, types = b.counts(), b.topics()
    width = max((len(t) for t in types), default=10)
    for topic in sorted(types):
        print(f'  {topic:<{width}} {counts[topic]:>8}  {types[topic]}')
    report = b.path / REPORT_NAME
    if report.exists():
        ok = json.loads(report.read_text()).get('all_ok')
        print(f'recording report: {report.name} (all topics on their grid: {ok})')
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    """Verify the bag and the stamp grid of each topic; 0 when clean, 1 otherwise."""
    b = open_bag(bag_dir_of(args.bag))
    times = b.log_times()
    clock = times.get('/clock')
    end = int(clock.max()) if clock is not None and len(clock) else None
    clean = bool(times) and any(len(t) for t in times.values())
    if not clean:
        print(f'BAD {b.path}: the bag holds no messages')
    for topic, t in sorted(times.items()):
        spec = TOPICS.get(topic) or spec_for(topic, b.topics()[topic])
        g = check_stamps(spec, t)
        # sim time starts at 0 in every ssm-sim run: the grid is counted from there, so a
        # topic whose first messages are lost (a repaired first chunk) shows it
        exp = None if end is None or g.first_ns is None else expected_count(spec, 0, end)
        head = 0 if exp is None or not g.first_ns else expected_count(spec, 0, g.first_ns) - 1
        tail = 0 if exp is None else max(0, exp - g.count - g.missing - head)  # after the last
        period = NS_PER_S // MOCAP_RATE_HZ if spec.grid == 'mocap' else spec.period_ns
        slack = 0 if exp is None else -(-END_SLACK_NS // period)  # in messages, >= 1
        bad = not g.ok or (exp is not None and g.count > exp) or head > 0 or tail > slack
        clean &= not bad
        extra = f', expected {exp}' if exp is not None else ''
        if head:
            extra += f', {head} missing at the start'
        if tail:
            extra += (f', {tail} short at the end (the run stopped mid-pipeline)'
                      if tail <= slack else f', {tail} missing at the end')
        print(f'{"BAD " if bad else "ok  "}{topic}: {g.count} messages{extra}, missing '
              f'{g.missing} in {g.gaps} gaps, {g.out_of_order} out of order, {g.off_grid} off grid')
    return 0 if clean else 1


#: sim time a topic may end short of /clock without being counted as lost [ns]: a run
#: stopped by a signal (or a repaired one) ends mid-pipeline (state, frame, command of the
#: last 3 steps); at least one message of slower topics
END_SLACK_NS = 3_000_000


def cmd_repair(args: argparse.Namespace) -> int:
    """Repair the bag in place and print what was recovered and lost."""
    report = repair(bag_dir_of(args.bag), force=args.force)
    print(json.dumps(report.to_dict(), indent=1) if args.json else report.text())
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point; BagErrors become one line on stderr and exit code 2."""
    ap = argparse.ArgumentParser(prog='scripts/bag', description=__doc__.split('\n')[0],
                                 epilog='scripts/bag play BAG --help: playback onto live topics '
                                        '(package ssm_playback)')
    sub = ap.add_subparsers(dest='cmd', required=True)
    for name, fn in (('info', cmd_info), ('check', cmd_check), ('repair', cmd_repair)):
        p = sub.add_parser(name, help=fn.__doc__)
        p.add_argument('bag', type=Path, help='bag directory')
        p.set_defaults(fn=fn)
        if name == 'repair':
            p.add_argument('--force', action='store_true', help='rewrite even an intact bag')
            p.add_argument('--json', action='store_true', help='print the report as JSON')
    args = ap.parse_args(argv)
    try:
        return args.fn(args)
    except BagError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    from ssm_common.cli_exit import run_main
    sys.exit(run_main(main))
