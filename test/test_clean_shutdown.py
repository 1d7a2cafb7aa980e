"""
System test: the whole suite stopped by SIGINT or SIGTERM prints nothing unclean and exits 0.

``hubo-bringup --motion walk --record BAG`` (the real nodes, each its own process, two warm
standbys, the recorder) walks for a second or two, then gets SIGINT (Ctrl-C) or SIGTERM
(``kill``). Its whole output, its own lines and every node's, must have no line containing
'FATAL', 'Traceback' or 'Exception in' (hubo_common.shutdown.UNCLEAN_MARKS), every child must
stop on the forwarded signal (no "still running: sending SIGTERM"), and the exit code must be
0. The failure this guards against was intermittent (a stream node's callback published after
rclpy's signal handler had shut its context down; the EventsExecutor logged it as FATAL). Each
node's own shutdown test repeats every signal at 1 kHz, three times, at different moments
(``src/*/test/test_node_shutdown.py``); here each signal stops the whole suite once, at its own
moment of the walk (WALK_S), because a suite start costs 20 s of CI. One more case stops
the suite after the trajectory node was SIGKILLed and came back in a warm standby: the standby
process, now the node, must stop as cleanly. Private domain 25 (+ HUBO_TEST_DOMAIN_OFFSET).
"""

import re
import signal
import time

from hubo_bringup.testing import EntryScriptRun as Run
from hubo_common.shutdown import unclean_lines
import pytest
from suite_run import domain, missing_nodes

MISSING = missing_nodes()
pytestmark = pytest.mark.skipif(bool(MISSING), reason=f'node modules missing: {MISSING}')

DOMAIN = 25
WALK_S = {signal.SIGINT: 1.0, signal.SIGTERM: 1.7}    # [s] walked before the signal
STOP_TIMEOUT_S = 30.0


def start(bag):
    run = Run('--motion', 'walk', '--record', str(bag), '--domain-id', str(domain(DOMAIN)))
    assert run.wait_line('playing walk:', 90.0), run.text
    return run


def stop(run, signum):
    """Send ``signum`` to the entry script; return its exit code (None if it did not exit)."""
    run.proc.send_signal(signum)
    try:
        return run.wait(timeout=STOP_TIMEOUT_S)
    except Exception:  # noqa: B902 - a hang is reported by the caller's assertion
        return None


def assert_clean(run, code):
    text = run.text
    assert code == 0, text
    assert unclean_lines(run.lines) == [], text
    assert 'still running: sending' not in text, text
    assert re.search(r'\[bringup\] stopped in [0-9.]+ s; exit code 0', text), text


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_stopping_the_walking_suite_is_clean(tmp_path, signum):
    run = start(tmp_path / 'bag')
    try:
        time.sleep(WALK_S[signum])
        code = stop(run, signum)
    finally:
        run.stop()
    assert_clean(run, code)
    # The nodes streamed until the signal (the vibration node prints its loop statistics when
    # it is destroyed, i.e. on the clean path only).
    assert re.search(r'\[hubo_vibration\] .*loop stats: steps=[1-9]', run.text), run.text


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_stopping_after_a_warm_restart_is_clean(tmp_path, signum):
    run = start(tmp_path / 'bag')
    try:
        victim = run.child('hubo_trajectory')
        assert victim is not None, run.text
        t_kill = time.time()
        victim.kill()
        t_warm = run.wait_for(re.escape('restarting hubo_trajectory (restart 1) in the warm '
                                        'standby'), 15.0, after=t_kill)
        assert t_warm is not None, run.text
        assert run.wait_for('playing walk:', 30.0, after=t_warm) is not None, run.text
        time.sleep(1.5)
        code = stop(run, signum)
    finally:
        run.stop()
    assert_clean(run, code)
