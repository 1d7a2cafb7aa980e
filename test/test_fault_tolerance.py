"""
Fault tolerance: SIGKILL of every node in turn during a recorded walk, of the recorder, SIGINT.

Private DDS domains 31..33 (31: this module's environment, 32: the node-kill run, 33: the
recorder-kill run), set at fixture time.

1. ``hubo-bringup --motion walk --record BAG``; a separate subscriber (own rclpy Context in this
   process, same QoS as the recorder) keeps every stream message and probes /hubo/compute_fk.
   SIGKILL kinematics, trajectory, dynamics, vibration a few seconds apart: the supervisor
   reports each death, starts the node again in its warm standby process, its output resumes (FK
   answers, /joint_states, /hubo/joint_torques, /hubo/vibration/state); the bag's gaps longer
   than a stall lie at the kills only and last no longer than that node's restart. Then SIGINT:
   exit 0, metadata.yaml written, every message the separate subscriber got is in the bag
   (matched by header stamp), but for the restart windows: a killed publisher's last sample can
   reach one subscriber only, and the two match the restarted one at different times.
2. The same walk, SIGKILL of the recorder: the unclosed bag reads back with
   ``hubo_bringup.bag.recover_bag``; only what the recorder received after its last flush is
   missing from it.
Timing (restart time against the 2 s goal) is printed by ``bench/faults``, not asserted here;
the bounds below only say "restarted", "resumed" and "lost no more than the last flush period".
The run code is shared with that script (``bench/_faults.py``).
"""

from pathlib import Path
import re
import sys

from hubo_bringup.bag import bag_summary
from hubo_bringup.supervisor import RestartPolicy
from hubo_description import registry
import pytest
from suite_run import domain, missing_nodes

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'bench'))

import _faults as faults  # noqa: E402, I100 - bench/ is put on the path above

MISSING = missing_nodes()
pytestmark = pytest.mark.skipif(bool(MISSING), reason=f'node modules missing: {MISSING}')

DOMAIN_MODULE, DOMAIN_KILL_NODES, DOMAIN_KILL_RECORDER = 31, 32, 33
RESTART_BOUND_S = 10.0     # "restarted at all" (the 2 s goal is measured by bench/faults)
STALL_BOUND_S = 1.5        # a gap away from the kills: a stall (VM scheduler, DDS) at most
FLUSH_SLACK_S = 0.25       # receive-time difference recorder / separate subscriber
# The recorder back later than the separate subscriber, at most: with warm restarts usually
# 0-10 ms, but 0.53 s and 0.83 s were seen, when the recorder had not yet completed its
# discovery of a young standby (docs/benchmarks.md); cold restarts were 0.6-1.4 s late.
MATCH_SLACK_S = 1.0


@pytest.fixture(scope='module')
def private_domain():
    """Give this module its own domain (31) for the test process and its children."""
    from hubo_common.testing import private_ros_domain
    with private_ros_domain(DOMAIN_MODULE) as domain_id:
        yield domain_id


@pytest.fixture(scope='module')
def kill_run(private_domain, tmp_path_factory):
    """Run the walk with every node SIGKILLed in turn, then SIGINT (about 36 s)."""
    bag = tmp_path_factory.mktemp('faults') / 'bag'
    res = faults.kill_nodes_run(bag, domain(DOMAIN_KILL_NODES), settle=2.0)
    return res, bag


@pytest.fixture(scope='module')
def recorder_run(private_domain, tmp_path_factory):
    """Run the walk with the recorder SIGKILLed after 4 s (about 17 s)."""
    base = tmp_path_factory.mktemp('recorder_kill')
    res = faults.recorder_kill_run(base / 'bag', base / 'recovered', domain(DOMAIN_KILL_RECORDER),
                                   record_s=4.0, after_s=6.0)
    return res, base


def test_every_node_is_restarted_and_its_output_resumes(kill_run):
    res, _ = kill_run
    assert [k.node for k in res.kills] == list(faults.VICTIMS), res.text
    for k in res.kills:
        assert k.t_reported is not None and k.t_respawn is not None, (k, res.text)
        assert k.t_kill < k.t_reported < k.t_respawn, k
        assert k.backoff == pytest.approx(RestartPolicy().backoff_initial), k  # a first failure
        assert k.new_pid is not None and k.new_pid != k.pid, k
        # Restarted in the warm standby (hubo_bringup.standby): that process is the node now.
        assert k.standby_pid is not None and k.new_pid == k.standby_pid, (k, res.text)
        assert k.restart_s is not None and 0.0 < k.restart_s < RESTART_BOUND_S, k
        assert k.watcher_restart_s is not None and k.watcher_restart_s < RESTART_BOUND_S, k
    assert 'failed for good' not in res.text
    assert res.exit_code == 0 and res.stop_s < 10.0, res.text[-3000:]


def test_the_streams_run_on_after_the_last_restart(kill_run):
    res, bag = kill_run
    streams = faults.read_bag_streams(bag)
    t_back = max(k.t_kill + k.restart_s for k in res.kills)
    for topic, msgs in streams.items():
        after = [t for t, _ in msgs if t * 1e-9 > t_back]
        assert len(after) > 100, (topic, len(after))      # 2 s at 100-200 Hz


def test_the_bag_has_gaps_only_at_the_restarts(kill_run):
    res, _ = kill_run
    for topic in faults.STREAMS:
        # Away from the kills: stalls only (the VM, DDS; 0.34 s is common, docs/benchmarks.md).
        elsewhere = res.gaps_elsewhere[topic]
        long = [(g, t) for g, t in elsewhere if g >= STALL_BOUND_S]
        assert not long, (topic, elsewhere, res.windows[topic],
                          '\n'.join(res.around(t, after=g + 1.0) for g, t in long))
        # At a kill: the bag resumes with the stream, no later than the separate subscriber
        # sees it again, so the bag's gap there is the outage of the restart and no longer.
        at_kills = res.restart_gaps[topic]
        assert at_kills, topic
        for t_kill, gap, bag_back, subscriber_back in at_kills:
            assert gap is not None and bag_back is not None and subscriber_back is not None, \
                (topic, t_kill, res.text[-2000:])
            assert bag_back < RESTART_BOUND_S, (topic, bag_back)
            assert bag_back <= subscriber_back + MATCH_SLACK_S, (topic, bag_back, subscriber_back)
            assert gap <= bag_back + STALL_BOUND_S, (topic, gap, bag_back)   # + the lead-in


def test_sigint_leaves_a_complete_bag(kill_run):
    from hubo_bringup.bag import bag_summary
    res, bag = kill_run
    assert (bag / 'metadata.yaml').is_file()
    topics, storage, version = bag_summary(bag)
    assert (storage, version) == ('mcap', 9)
    printed = dict(re.findall(r'\[hubo_recorder\]\s+(/\S+)\s+(\d+)', res.text))
    assert {t: int(n) for t, n in printed.items()} == {t: n for t, (_, n) in topics.items()}
    for topic in faults.STREAMS:
        assert res.counts_watcher[topic] > 1000, (topic, res.counts_watcher)
        assert res.counts_bag[topic] == topics[topic][1]
        # Every message the separate subscriber received is in the bag, except during a
        # restart window (from the killed publisher's last, maybe half-delivered sample just
        # before the kill until the first message in the bag again): there the two subscribers
        # match the restarted publisher at different times (DDS discovery, volatile QoS).
        assert res.missing_in_bag[topic] == [], (
            topic, [round(t, 4) for t in res.missing_in_bag[topic][:5]],
            'kills:', [(k.node, round(k.t_kill, 4)) for k in res.kills],
            'windows:', [(round(a, 4), round(b, 4)) for a, b in res.windows[topic]])
        # After the last restart: the same messages in both, to the message.
        n_bag, n_watcher = res.tail_counts[topic]
        assert n_bag == n_watcher > 100, (topic, n_bag, n_watcher)


def test_a_sigkilled_recorder_bag_reads_back(recorder_run):
    from hubo_bringup.bag import bag_summary
    res, base = recorder_run
    assert not res.metadata_written            # killed: no metadata.yaml, no MCAP summary
    assert res.chunks, 'no chunk reached the disk'
    topics, storage, _ = bag_summary(base / 'recovered')
    assert storage == 'mcap'
    last_flush = max(end for _, end in res.chunks)
    for topic in faults.STREAMS:
        assert res.recovered[topic] > 300, (topic, res.recovered)      # 4 s of the walk
        assert topics[topic][1] == res.recovered[topic]
        # Only messages received after the last flush are lost.
        lost = res.lost_times[topic]
        assert all(t > last_flush - FLUSH_SLACK_S for t in lost), (topic, last_flush, lost)
    assert res.t_kill - last_flush < 2.0, (res.t_kill, last_flush)   # flushes every 0.5 s


def test_a_sigkilled_recorder_is_restarted_and_records_again(recorder_run):
    res, base = recorder_run
    assert not any('exists already' in line for line in res.recorder_restarts), \
        res.recorder_restarts
    assert 'failed for good' not in res.text
    # The restarted recorder writes the rest of the run next to the killed one's bag.
    topics, _, _ = bag_summary(base / 'bag_1')
    assert topics.get(registry.JOINT_STATES, ('', 0))[1] > 0, topics
