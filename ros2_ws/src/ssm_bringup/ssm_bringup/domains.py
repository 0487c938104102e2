"""Which DDS domain (``ROS_DOMAIN_ID``) a run uses, so that two runs never share a graph.

Two ssm-sim graphs on one domain see each other's topics: every message arrives twice and
the lockstep plant pairs commands from the wrong controller. A run therefore takes a domain
for itself before it starts anything:

* ``auto`` (default): the caller's domain (``ROS_DOMAIN_ID``, 0 when unset) when it is free,
  so ``ros2 topic echo`` in another shell sees the run as before; else the first free domain
  of ``AUTO_RANGE``, printed with the command to inspect it.
* ``N``: domain N, refused (naming the other run) when it is busy.
* ``env``: the caller's domain without any check (today's behaviour, for users who want it).

A domain is busy when another launcher on this machine holds its lock file (an exclusive
``flock`` under ``LOCK_DIR``, released by the kernel when that process ends, however it
ends), or when a discovery probe on the domain finds a node of the ssm-sim graph (a graph
started by hand, by ``ros2 launch``, or on another machine). The lock is the reliable part,
the probe the courteous one: DDS discovery has no "nobody is here" answer, so it only waits
``PROBE_S``. Hand-written (no library offers a domain allocator): fcntl locks plus one
rclpy context per probe.
"""
from __future__ import annotations

import fcntl
import json
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, TextIO

#: where the per-domain lock files live (one machine, every user of it)
LOCK_DIR = Path(tempfile.gettempdir()) / 'ssm-sim-domains'
#: domains ``auto`` moves to when the caller's is busy: clear of 0 and of the test suite's
#: 30..101 (tests/conftest.py); Fast DDS ports of domains >= 102 fall in Linux's ephemeral range
AUTO_RANGE = range(1, 30)
#: how long a discovery probe listens for nodes of another graph [s]
PROBE_S = 1.0
MAX_DOMAIN = 232  # ROS 2's largest domain id on Linux


class DomainError(ValueError):
    """The asked-for domain is busy or not a domain id; the message names the other run."""


@dataclass
class DomainLease:
    """A domain taken for one run; ``release()`` (or the process ending) frees it."""

    domain: int
    note: str                  # why this domain (printed by the launcher), '' when obvious
    _file: TextIO | None = None

    def release(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


def parse_mode(text: str) -> str | int:
    """``auto``, ``env`` or a domain id 0..232 from the ``--domain`` option."""
    if text in ('auto', 'env'):
        return text
    try:
        n = int(text)
    except ValueError:
        n = -1
    if not 0 <= n <= MAX_DOMAIN:
        raise DomainError(f'--domain {text!r}: expected auto, env or a domain id 0..{MAX_DOMAIN}')
    return n


def caller_domain(env: dict[str, str]) -> int:
    """The caller's ``ROS_DOMAIN_ID`` (0 when unset or empty)."""
    text = env.get('ROS_DOMAIN_ID', '').strip()
    try:
        n = int(text) if text else 0
    except ValueError:
        raise DomainError(f'ROS_DOMAIN_ID={text!r} is not a domain id 0..{MAX_DOMAIN}') from None
    if not 0 <= n <= MAX_DOMAIN:
        raise DomainError(f'ROS_DOMAIN_ID={n} is not a domain id 0..{MAX_DOMAIN}')
    return n


def try_lock(domain: int, owner: dict) -> tuple[TextIO | None, dict | None]:
    """Take domain's lock file: (open file, None), or (None, what its holder wrote)."""
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    try:
        os.chmod(LOCK_DIR, 0o1777)  # shared by every user of the machine, like /tmp
    except OSError:
        pass
    f = open(LOCK_DIR / f'{domain}.lock', 'a+')
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.seek(0)
        try:
            holder = json.loads(f.read() or '{}')
        except ValueError:
            holder = {}
        f.close()
        return None, holder
    f.seek(0)
    f.truncate()
    f.write(json.dumps(owner))
    f.flush()
    return f, None


def probe(domain: int, names: Iterable[str], seconds: float = PROBE_S) -> list[str]:
    """Nodes named ``names`` that discovery finds on ``domain`` within ``seconds``."""
    import rclpy

    wanted = set(names)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    try:
        node = rclpy.create_node(f'ssm_domain_probe_{os.getpid()}', context=ctx,
                                 start_parameter_services=False, enable_rosout=False)
        end = time.monotonic() + seconds
        found: set[str] = set()
        while time.monotonic() < end:
            found |= {f'{ns.rstrip("/")}/{n}' for n, ns in node.get_node_names_and_namespaces()
                      if n in wanted}
            time.sleep(0.05)
        node.destroy_node()
        return sorted(found)
    finally:
        rclpy.try_shutdown(context=ctx)


def _busy(domain: int, holder: dict | None, nodes: list[str]) -> str:
    if holder is not None:
        who = holder.get('out') or 'another launcher'
        return f'domain {domain} is used by the run in {who} (pid {holder.get("pid", "?")})'
    return f'domain {domain} has nodes of another ssm-sim graph: {", ".join(nodes)}'


def acquire(mode: str | int, env: dict[str, str], names: Iterable[str], owner: dict,
            *, probe_s: float = PROBE_S) -> DomainLease:
    """The domain for a run (see the module docstring); raises DomainError when none fits."""
    names = list(names)
    if mode == 'env':
        return DomainLease(caller_domain(env), '')

    def take(domain: int) -> tuple[DomainLease | None, str]:
        f, holder = try_lock(domain, owner)
        if f is None:
            return None, _busy(domain, holder, [])
        found = probe(domain, names, probe_s) if probe_s > 0 else []
        if found:
            f.close()
            return None, _busy(domain, None, found)
        return DomainLease(domain, '', f), ''

    if isinstance(mode, int):
        lease, why = take(mode)
        if lease is None:
            raise DomainError(f'{why}; choose another with --domain N, or --domain auto')
        return lease
    first = caller_domain(env)
    lease, why = take(first)
    if lease is not None:
        return lease
    for domain in AUTO_RANGE:
        if domain == first:
            continue
        lease, _ = take(domain)
        if lease is not None:
            lease.note = f'{why}; this run uses domain {domain}'
            return lease
    raise DomainError(f'{why}, and every domain of {AUTO_RANGE.start}..{AUTO_RANGE.stop - 1} is '
                      f'busy too; stop a run or give --domain N')
