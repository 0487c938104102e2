"""Repair a damaged bag: recover what is readable of its MCAP file and rewrite it.

A recorder killed with SIGKILL (or a full disk) leaves an MCAP file without summary and
footer, cut anywhere, and no metadata.yaml. ``repair`` reads the records in order
(``ssm_bag.repair_scan``: a damaged stretch in the middle is skipped up to the next whole,
CRC-checked chunk; the reading ends where nothing whole follows), writes the recovered
messages to a new, indexed MCAP file plus metadata.yaml (the damaged file is kept beside it
as ``*.mcap.damaged``), and reports per topic what was recovered (count, last stamp, holes)
and what was lost: the skipped and the unreadable tail bytes, and the messages the topic's
stamp grid says are missing up to the last recovered /clock.
"""
from __future__ import annotations

import json
import shutil
from dataclasses import asdict, dataclass, field
from pathlib import Path

import yaml

from ssm_bag.reader import check_mcap, find_mcap
from ssm_bag.writer import BagWriter
from ssm_bag.errors import BagError
from ssm_bag.gaps import GapCounter
from ssm_bag.repair_scan import scan
from ssm_common.topics import expected_count, spec_for



@dataclass
class TopicRecovery:
    """What repair recovered of one topic (stamps [ns])."""

    type: str
    count: int
    first_ns: int | None
    last_ns: int | None
    expected: int | None  # by the topic's grid, up to the last recovered /clock
    missing: int | None   # expected - count (holes plus the lost tail)
    gaps: int             # holes inside the recovered stamps


@dataclass
class RepairReport:
    """Outcome of ``repair``: what was wrong, what was recovered, what was lost."""

    bag_dir: str
    problem: str
    rewritten: bool
    original_bytes: int
    recovered_bytes: int        # read bytes of the damaged file [B]
    lost_tail_bytes: int        # unreadable tail [B]
    damaged_copy: str | None
    last_clock_ns: int | None
    messages: int
    topics: dict[str, TopicRecovery] = field(default_factory=dict)
    skipped_bytes: int = 0      # damaged stretches in the middle, skipped [B]
    skipped_ranges: list[tuple[int, int]] = field(default_factory=list)  # [start, end) [B]
    unattributed: int = 0       # read, but their channel was defined in a damaged stretch
    # recovered_bytes + skipped_bytes + lost_tail_bytes == original_bytes

    def to_dict(self) -> dict:
        """JSON-ready form."""
        return asdict(self)

    def text(self) -> str:
        """Human summary: one line for the file, one per topic."""
        if not self.rewritten:
            return f'{self.bag_dir}: {self.problem}; nothing to repair'
        lines = [f'{self.bag_dir}: {self.problem}',
                 f'  recovered {self.messages} messages from {self.recovered_bytes} of '
                 f'{self.original_bytes} bytes; lost tail {self.lost_tail_bytes} bytes; '
                 f'damaged file kept as {self.damaged_copy}']
        if self.skipped_ranges:
            where = ', '.join(f'{a}-{b}' for a, b in self.skipped_ranges)
            lines.append(f'  skipped {self.skipped_bytes} damaged bytes in the middle (offsets '
                         f'{where}); the messages after them are recovered, with holes')
        if self.unattributed:
            lines.append(f'  dropped {self.unattributed} readable messages whose channel was '
                         f'defined in a damaged stretch (and the file has no readable index)')
        width = max((len(n) for n in self.topics), default=10)
        for name, r in self.topics.items():
            last = '-' if r.last_ns is None else f'{r.last_ns / 1e9:.3f} s'
            lost = '' if r.missing is None else f', missing {r.missing} of {r.expected}'
            holes = f' ({r.gaps} holes)' if r.gaps else ''
            lines.append(f'  {name:<{width}} {r.count:>8} recovered, last {last}{lost}{holes}')
        return '\n'.join(lines)


def diagnose(bag_dir: Path) -> str | None:
    """What is wrong with the bag (one phrase), or None when it opens and every message reads."""
    from ssm_bag.reader import open_bag
    try:
        open_bag(bag_dir).verify()
    except BagError as exc:
        return f'{type(exc).__name__}: {str(exc).split(";")[0]}'
    return None


def _salvage_custom_data(bag_dir: Path) -> dict[str, str]:
    """The ``custom_data`` pairs of a metadata.yaml that may itself be damaged.

    Whatever mapping of scalars is readable is kept (undecodable bytes replaced), so that
    a bag whose metadata.yaml has, say, a broken ``message_count`` keeps the analysis'
    parameters (``l_f``, ``l_r``); otherwise nothing.
    """
    path = bag_dir / 'metadata.yaml'
    try:
        doc = yaml.safe_load(path.read_bytes().decode('utf-8', errors='replace'))
        custom = doc['rosbag2_bagfile_information'].get('custom_data')
    except (OSError, yaml.YAMLError, TypeError, KeyError, AttributeError):
        return {}
    if not isinstance(custom, dict):
        return {}
    return {str(k): str(v) for k, v in custom.items() if isinstance(v, (str, int, float, bool))}


def repair(bag_dir: Path | str, *, force: bool = False) -> RepairReport:
    """Recover the readable part of a damaged bag in place (see module docstring).

    Args:
        bag_dir: the bag directory.
        force: rewrite even a bag that opens cleanly.

    Raises:
        BagNotFoundError: no bag there. RepairError: not even the MCAP header is readable.
    """
    bag_dir = Path(bag_dir)
    mcap_path = find_mcap(bag_dir)
    size = mcap_path.stat().st_size
    problem = diagnose(bag_dir)
    if problem is None and not force:
        return RepairReport(str(bag_dir), 'bag is intact', False, size, size, 0, None, None, 0)
    custom = _salvage_custom_data(bag_dir)
    found = scan(mcap_path)
    schemas, channels, messages, good = found.schemas, found.channels, found.messages, found.end
    tmp = bag_dir.parent / f'.{bag_dir.name}.repair'
    if tmp.exists():
        shutil.rmtree(tmp)
    writer = BagWriter(tmp / bag_dir.name, custom_data=custom, max_chunk_bytes=4 << 20,
                       max_chunk_age_s=1e9, compression='zstd')
    recs, gap = {}, {}
    for cid, ch in channels.items():
        msgtype = schemas[ch.schema_id].name if ch.schema_id in schemas else None
        if msgtype is None:
            continue
        spec = spec_for(ch.topic, msgtype)
        recs[cid] = writer.add_topic(spec)
        gap[cid] = GapCounter(spec)
    last_clock = None
    unattributed = 0
    for m in messages:
        if m.channel_id not in recs:
            unattributed += 1  # its channel (or schema) was defined in a damaged stretch
            continue
        writer.write(recs[m.channel_id], m.log_time, m.data)
        gap[m.channel_id].feed(m.log_time)
        if channels[m.channel_id].topic == '/clock':
            last_clock = m.log_time if last_clock is None else max(last_clock, m.log_time)
    writer.close()
    damaged = mcap_path.with_name(mcap_path.name + '.damaged')
    mcap_path.replace(damaged)
    new_mcap = writer.mcap_path
    shutil.move(str(new_mcap), str(bag_dir / new_mcap.name))
    shutil.move(str(writer.bag_dir / 'metadata.yaml'), str(bag_dir / 'metadata.yaml'))
    shutil.rmtree(tmp)
    check_mcap(bag_dir / new_mcap.name, bag_dir)  # the result must open
    topics = {}
    for cid, rec in recs.items():
        g = gap[cid]
        exp = None
        if last_clock is not None and rec.spec.grid != 'none':
            exp = expected_count(rec.spec, 0, last_clock)  # sim time starts at 0
        topics[rec.spec.name] = TopicRecovery(
            rec.spec.msgtype, rec.count, g.first_ns, g.last_ns, exp,
            None if exp is None else max(0, exp - rec.count), g.gaps)
    report = RepairReport(str(bag_dir), problem or 'forced rewrite', True, size,
                          good - found.skipped_bytes, size - good, str(damaged), last_clock,
                          sum(r.count for r in recs.values()), topics, found.skipped_bytes,
                          found.skipped, unattributed)
    (bag_dir / 'repair_report.json').write_text(json.dumps(report.to_dict(), indent=1))
    return report
