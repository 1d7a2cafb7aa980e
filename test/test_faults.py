"""
Fault test: SIGKILL of a node while the suite runs, SIGINT of the entry script, bag complete.

1. ``hubo-bringup --record BAG`` playing the walk (looping, no duration);
2. SIGKILL the dynamics node: the supervisor says so, restarts it, torques flow again;
3. SIGINT the entry script: everything stops within a few seconds, exit code 0, no process
   left, and the bag is complete: metadata.yaml written, every topic readable, the counts the
   recorder printed equal the bag's.
Also: ``--single-process`` runs the same suite in one process.
"""

import re
import signal
import time

from hubo_bringup.testing import EntryScriptRun as Run
from hubo_common.testing import wait_for
from hubo_description import registry
import psutil
import pytest
from suite_run import domain, missing_nodes

MISSING = missing_nodes()
pytestmark = pytest.mark.skipif(bool(MISSING), reason=f'node modules missing: {MISSING}')


def test_sigkill_a_node_then_sigint_the_suite(tmp_path):
    from hubo_bringup.bag import bag_summary, flushed_log_times, read_messages
    bag = tmp_path / 'bag'
    run = Run('--record', str(bag), '--domain-id', str(domain(18)))
    try:
        assert run.wait_line('playing walk:', 60.0), run.text
        # Torques recorded before the kill (checked below): wait until the bag on disk has them.
        assert wait_for(lambda: len(flushed_log_times(bag, registry.JOINT_TORQUES)) > 20, 30.0,
                        period=0.25), run.text
        victim = run.child('hubo_dynamics')
        assert victim is not None, run.text
        t_kill = time.time()
        victim.send_signal(signal.SIGKILL)
        assert run.wait_line(f'hubo_dynamics (pid {victim.pid}) killed by SIGKILL', 10.0)
        t_restart = run.wait_for(re.escape('restarting hubo_dynamics (restart 1)'), 10.0)
        assert t_restart is not None, run.text
        new = run.child('hubo_dynamics', not_pid=victim.pid)
        assert new is not None and new.pid != victim.pid
        # The new node is up when it logs the latched plan it received: a line after the
        # restart line (the killed node's output was all printed before "killed by").
        assert run.wait_for(r'\[hubo_dynamics\] \[INFO\].*torques out', 30.0,
                            after=t_restart) is not None, run.text
        # Then let it work: wait until the bag on disk has the torques checked below.
        assert wait_for(lambda: sum(1 for t in flushed_log_times(bag, registry.JOINT_TORQUES)
                                    if t > t_kill + 1.0) > 100, 30.0, period=0.25), run.text
        children = psutil.Process(run.proc.pid).children(recursive=True)
        assert len(children) >= 5
        t_int, t_sigint = time.monotonic(), time.time()
        run.proc.send_signal(signal.SIGINT)
        code = run.wait(timeout=30.0)
        took = time.monotonic() - t_int
    finally:
        run.stop()
    assert code == 0, run.text
    assert took < 10.0, took
    alive = [c for c in children if c.is_running() and c.status() != psutil.STATUS_ZOMBIE]
    assert not alive, alive
    assert 'failed for good' not in run.text

    assert (bag / 'metadata.yaml').is_file()
    topics, storage, version = bag_summary(bag)
    assert (storage, version) == ('mcap', 9)
    printed = dict(re.findall(r'\[hubo_recorder\]\s+(/\S+)\s+(\d+)', run.text))
    assert printed and {t: int(n) for t, n in printed.items()} == \
        {t: n for t, (_, n) in topics.items()}
    torque_times = [t * 1e-9 for _, t, _ in read_messages(bag, topics={registry.JOINT_TORQUES})]
    before = [t for t in torque_times if t < t_kill]
    after = [t for t in torque_times if t > t_kill + 1.0]
    assert len(before) > 20 and len(after) > 100, (len(before), len(after))
    gap = max(b - a for a, b in zip(torque_times[:-1], torque_times[1:]))
    assert gap < 10.0
    # The stream never stopped while the dynamics node was killed and restarted (up to the
    # SIGINT: the shutdown that follows stops the nodes one after the other).
    js = [t * 1e-9 for _, t, _ in read_messages(bag, topics={registry.JOINT_STATES})
          if t * 1e-9 < t_sigint]
    gaps = [(b - a, round(a - t_kill, 3)) for a, b in zip(js[:-1], js[1:])]
    assert max(gaps)[0] < 0.5, f'largest gap, and where it starts after the kill [s]: {max(gaps)}'


def test_single_process_suite_records_the_same_topics(tmp_path):
    from hubo_bringup.bag import bag_summary
    bag = tmp_path / 'bag'
    run = Run('--single-process', '--duration', '4', '--record', str(bag), '--domain-id',
              str(domain(19)))
    try:
        code = run.wait(timeout=120.0)
    finally:
        run.stop()
    assert code == 0, run.text
    assert 'hubo_suite (pid' in run.text and '(single process)' in run.text
    topics, _, _ = bag_summary(bag)
    for topic in (registry.JOINT_STATES, registry.JOINT_TORQUES, registry.VIBRATION_STATE,
                  registry.TRAJECTORY, registry.TRAJECTORY_TORQUES):
        assert topics.get(topic, (None, 0))[1] > 0, topics
