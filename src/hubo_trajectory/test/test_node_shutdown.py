"""
The node as a process stops cleanly on SIGINT and on SIGTERM while it streams /joint_states.

Clean: exit code 0 and no output line with 'FATAL', 'Traceback' or 'Exception in'
(hubo_common.shutdown.UNCLEAN_MARKS). The failure was intermittent (the timer callback
published after rclpy's signal handler had shut the context down), so every signal is tried
REPEATS times, at 1 kHz so that a callback is likely to be under way when the signal lands. A
second signal while the node stops (``kill`` twice; a follow-up SIGTERM) changes nothing: not
even in the interpreter's own exit, where Python puts the default handlers back.
"""

import signal
import time

from hubo_common.ros import STREAM_QOS
from hubo_common.shutdown import unclean_lines
from hubo_common.testing import client_node, node_process, signal_while_running, wait_for
from hubo_description import registry
import pytest
from sensor_msgs.msg import JointState

REPEATS = 3
STOP_TIMEOUT_S = 15.0


@pytest.fixture(scope='module')
def ros():
    with client_node('trajectory_shutdown_probe') as (node, executor):
        yield node, executor


@pytest.mark.parametrize('repeat', range(REPEATS))
@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_signal_while_streaming_stops_the_node_cleanly(ros, signum, repeat):
    node, executor = ros
    got = []
    sub = node.create_subscription(JointState, registry.JOINT_STATES, got.append, STREAM_QOS)
    spin = lambda: executor.spin_once(timeout_sec=0.01)  # noqa: E731
    try:
        proc = signal_while_running('hubo_trajectory.node', signum, spin, lambda: len(got) > 200,
                                    ros_args=['-p', 'rate:=1000.0', '-p', 'initial_motion:=walk'],
                                    delay=0.1 * repeat, stop_timeout=STOP_TIMEOUT_S)
    finally:
        node.destroy_subscription(sub)
    assert proc.stopped_code == 0, proc.output
    assert unclean_lines(proc.output) == [], proc.output


@pytest.mark.parametrize('gap', [0.0, 0.1])
@pytest.mark.parametrize('second', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_second_signal_while_stopping_changes_nothing(ros, second, gap):
    """``kill`` twice (or a test's follow-up SIGTERM): still exit code 0, still clean."""
    node, executor = ros
    got = []
    sub = node.create_subscription(JointState, registry.JOINT_STATES, got.append, STREAM_QOS)
    spin = lambda: executor.spin_once(timeout_sec=0.01)  # noqa: E731
    try:
        with node_process('hubo_trajectory.node', ros_args=['-p', 'rate:=1000.0']) as proc:
            assert wait_for(lambda: len(got) > 200, 30.0, spin), 'no /joint_states'
            proc.send_signal(signal.SIGTERM)
            time.sleep(gap)
            if proc.poll() is None:
                proc.send_signal(second)
            code = proc.wait(timeout=STOP_TIMEOUT_S)
    finally:
        node.destroy_subscription(sub)
    assert code == 0, proc.output
    assert unclean_lines(proc.output) == [], proc.output
