"""
The bag / separate-subscriber comparison of the fault runs (``bench/_faults.compare``).

Synthetic message lists, no ROS: which messages the bag lacks count as losses of the recorder,
and which belong to a restart window (the killed node's last, half-delivered sample; the
restarted node's first samples, matched by the subscriber before the recorder).
"""

import doctest
from pathlib import Path
import sys

from hubo_description import registry
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'bench'))

import _faults as faults  # noqa: E402, I100 - bench/ is put on the path above

NS = 1_000_000_000
TOPIC = registry.VIBRATION_STATE
T_KILL = 105.005          # [s]


def ns(t):
    return int(round(t * NS))


def stream(t0, t1, period=0.01, latency=0.001):
    """(receive time [ns], stamp [ns]) of samples stamped t0, t0 + period, ... < t1 [s]."""
    n = int(round((t1 - t0) / period))
    return [(ns(t0 + i * period + latency), ns(t0 + i * period)) for i in range(n)]


def drop(msgs, *stamps):
    cut = {ns(s) for s in stamps}
    return [m for m in msgs if m[1] not in cut]


@pytest.fixture
def run():
    """
    One vibration-node kill at T_KILL: the killed node's samples 100.00-105.00 s, the new one's
    from 105.50 s; the subscriber has them from 105.50 s, the recorder from 105.80 s.
    """
    old, new = stream(100.0, 105.01), stream(105.5, 110.0)
    new = [m for m in new if not ns(108.0) <= m[1] < ns(108.3)]   # stall: 107.99 -> 108.3 s
    watcher = old + new
    # The kill came while the last sample (105.00) was being delivered: subscriber only.
    bag = drop(old, 105.0)
    # A sample of the killed node reached the recorder late (0.1 s after its stamp).
    bag = [(r + ns(0.1), s) if s == ns(104.99) else (r, s) for r, s in bag]
    bag += [m for m in new if m[1] >= ns(105.8)]
    # The subscriber took the new node's sample 105.79 late, after the recorder's first one.
    watcher = [(r + ns(0.02), s) if s == ns(105.79) else (r, s) for r, s in watcher]
    # Two real losses of the recorder, away from the restart.
    bag = drop(bag, 104.0, 107.0)
    res = faults.KillNodesResult(kills=[faults.Kill('hubo_vibration', 1, T_KILL)])
    streams = {t: list(bag) for t in faults.STREAMS}
    received = {t: list(watcher) for t in faults.STREAMS}
    faults.compare(res, streams, received)
    return res


def test_only_losses_away_from_the_restart_count_against_the_recorder(run):
    for topic in faults.INTERRUPTS['hubo_vibration']:
        assert run.missing_in_bag[topic] == pytest.approx([104.001, 107.001], abs=1e-9)
        # In the window: the half-delivered last sample and the new node's 105.50-105.79 s.
        assert len(run.lost_at_rediscovery[topic]) == 1 + 30
    # No kill feeds these two topics: every message the bag lacks is a loss.
    for topic in (registry.JOINT_STATES, registry.JOINT_TORQUES):
        assert len(run.missing_in_bag[topic]) == 1 + 2 + 30
        assert run.lost_at_rediscovery[topic] == []


def test_the_restart_is_timed_from_the_new_nodes_first_message(run):
    kill, = run.kills
    # Not the killed node's sample that reached the bag 0.085 s after the kill.
    assert kill.restart_s == pytest.approx(105.801 - T_KILL, abs=1e-9)
    assert kill.watcher_restart_s == pytest.approx(105.501 - T_KILL, abs=1e-9)
    (t_kill, gap, bag_back, subscriber_back), = run.restart_gaps[TOPIC]
    assert (t_kill, bag_back, subscriber_back) == pytest.approx(
        (T_KILL, 105.801 - T_KILL, 105.501 - T_KILL), abs=1e-9)
    assert gap == pytest.approx(105.801 - 105.091, abs=1e-9)   # from the late-delivered sample


def test_after_the_restart_both_have_the_same_messages(run):
    n_bag, n_watcher = run.tail_counts[TOPIC]
    # Stamped after the window (105.801 s) + 0.5 s: 106.31-109.99 s but the stall's 30; the
    # bag lacks 107.0 s.
    assert (n_bag, n_watcher) == (338, 339)


def test_a_stall_is_a_gap_elsewhere_and_the_restart_is_not(run):
    for topic in faults.INTERRUPTS['hubo_vibration']:
        assert run.gaps_elsewhere[topic] == [(0.31, pytest.approx(107.991, abs=1e-9))]
    # Without a kill, the late sample and the restart make gaps elsewhere too.
    assert [g for g, _ in run.gaps_elsewhere[registry.JOINT_STATES]] == [0.11, 0.71, 0.31]


def test_doctests_of_the_fault_helpers():
    failures, tried = doctest.testmod(faults)
    assert tried >= 2 and failures == 0


def test_a_node_that_never_comes_back_leaves_open_windows():
    res = faults.KillNodesResult(kills=[faults.Kill('hubo_vibration', 1, T_KILL)])
    old = stream(100.0, 105.01)
    faults.compare(res, {t: list(old) for t in faults.STREAMS},
                   {t: list(old) for t in faults.STREAMS})
    kill, = res.kills
    assert kill.restart_s is None and kill.watcher_restart_s is None
    (_, gap, bag_back, subscriber_back), = res.restart_gaps[TOPIC]
    assert gap is None and bag_back is None and subscriber_back is None
    assert res.tail_counts[TOPIC] == (0, 0)
    assert res.missing_in_bag[TOPIC] == []
