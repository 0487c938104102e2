"""Stamp pairing (camera, controller) and the plant's start/follower gates."""
from __future__ import annotations

from ssm_common.pairing import StampPairer
from ssm_vehicle_sim.core.gates import FollowerGate, StartGate


def test_pairs_in_either_arrival_order():
    p = StampPairer()
    assert p.add_a(1, 'a1') is None
    assert p.add_b(1, 'b1') == (1, 'a1', 'b1')
    assert p.add_b(2, 'b2') is None
    assert p.add_a(2, 'a2') == (2, 'a2', 'b2')


def test_older_unpaired_items_are_dropped_and_counted():
    p = StampPairer()
    p.add_a(1, 'a1')
    p.add_a(2, 'a2')
    assert p.add_b(2, 'b2') == (2, 'a2', 'b2')
    assert p.dropped == 1
    assert p.add_b(1, 'late') is None  # older than the last pair: refused
    assert p.dropped == 2


def test_pending_is_bounded():
    p = StampPairer(max_pending=3)
    for t in range(10):
        p.add_a(t, t)
    assert p.dropped == 7


def test_start_gate_lists_missing_nodes():
    g = StartGate(['camera', 'controller'])
    assert g.missing(['camera']) == ['controller']
    assert not g.ready(['camera'])
    assert g.ready(['controller', 'camera', 'other'])


def test_follower_gate_window():
    g = FollowerGate(['/r', '/m'], window_ns=200)
    assert g.allows(199)          # nobody reported: the first window never waits
    assert not g.allows(200)
    g.update('/r', 150)
    g.update('/m', 100)
    assert g.allows(300) and not g.allows(301)
    assert '/m at' in g.describe_lag(301)
    g.update('/m', 50)            # progress never goes back
    assert g.allows(300)
