"""Domain selection of a run (ssm_bringup.domains): locks, refusals, auto's choice."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from ssm_bringup import domains


@pytest.fixture
def lock_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(domains, 'LOCK_DIR', tmp_path / 'locks')
    return tmp_path / 'locks'


def _hold(lock_dir, domain: int, out: str) -> subprocess.Popen:
    """Another process holding domain's lock, as a second launcher would."""
    code = ('import sys, time; from pathlib import Path; from ssm_bringup import domains; '
            f'domains.LOCK_DIR = Path({str(lock_dir)!r}); '
            f'f, h = domains.try_lock({domain}, {{"pid": 1, "out": {out!r}}}); '
            'print("held" if f else "busy", flush=True); time.sleep(60)')
    proc = subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == 'held'
    return proc


@pytest.mark.parametrize('text,expect', [('auto', 'auto'), ('env', 'env'), ('0', 0), ('232', 232)])
def test_parse_mode_accepts(text, expect):
    assert domains.parse_mode(text) == expect


@pytest.mark.parametrize('text', ['-1', '233', 'x', '1.5', ''])
def test_parse_mode_refuses_with_the_allowed_values(text):
    with pytest.raises(domains.DomainError, match=r'auto, env or a domain id 0\.\.232'):
        domains.parse_mode(text)


def test_caller_domain_defaults_to_0_and_refuses_garbage():
    assert domains.caller_domain({}) == 0 and domains.caller_domain({'ROS_DOMAIN_ID': ' 7 '}) == 7
    with pytest.raises(domains.DomainError, match='ROS_DOMAIN_ID'):
        domains.caller_domain({'ROS_DOMAIN_ID': 'seven'})


def test_auto_takes_the_callers_domain_when_free_and_moves_when_it_is_held(lock_dir):
    env = {'ROS_DOMAIN_ID': '5'}
    first = domains.acquire('auto', env, ['vehicle_sim'], {'pid': 1, 'out': 'a'}, probe_s=0)
    assert (first.domain, first.note) == (5, '')
    second = domains.acquire('auto', env, ['vehicle_sim'], {'pid': 2, 'out': 'b'}, probe_s=0)
    assert second.domain == domains.AUTO_RANGE.start and 'used by the run in a' in second.note
    assert json.loads((lock_dir / '5.lock').read_text()) == {'pid': 1, 'out': 'a'}
    first.release()
    again = domains.acquire('auto', env, ['vehicle_sim'], {'pid': 3, 'out': 'c'}, probe_s=0)
    assert again.domain == 5
    again.release()
    second.release()


def test_a_given_domain_that_another_process_holds_is_refused_naming_it(lock_dir):
    holder = _hold(lock_dir, 9, 'runs/other')
    try:
        with pytest.raises(domains.DomainError, match=r'domain 9 is used by the run in runs/other'):
            domains.acquire(9, {}, ['vehicle_sim'], {'pid': 2, 'out': 'b'}, probe_s=0)
    finally:
        holder.kill()
        holder.wait()
    # the kernel releases the lock of a process however it ends
    lease = domains.acquire(9, {}, ['vehicle_sim'], {'pid': 2, 'out': 'b'}, probe_s=0)
    assert lease.domain == 9
    lease.release()


def test_env_takes_the_callers_domain_without_any_check(lock_dir):
    a = domains.acquire('auto', {'ROS_DOMAIN_ID': '3'}, [], {'pid': 1}, probe_s=0)
    b = domains.acquire('env', {'ROS_DOMAIN_ID': '3'}, [], {'pid': 2}, probe_s=0)
    assert a.domain == b.domain == 3
    a.release()
