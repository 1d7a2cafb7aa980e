"""
The node as a process stops cleanly on SIGINT and on SIGTERM while it streams torques.

This test feeds /joint_states at about 1 kHz and the node answers each sample on
/hubo/joint_torques; the signal comes while both go on. Clean: exit code 0 and no output line
with 'FATAL', 'Traceback' or 'Exception in' (hubo_common.shutdown.UNCLEAN_MARKS). The
failure was intermittent (a subscription callback published after rclpy's signal handler had
shut the context down; the EventsExecutor logged it as FATAL), so every signal is tried REPEATS
times.
"""

import signal

from hubo_common.ros import STREAM_QOS
from hubo_common.shutdown import unclean_lines
from hubo_common.testing import client_node, signal_while_running
from hubo_description import registry
from hubo_description.model import load_model
import pytest
from sensor_msgs.msg import JointState

REPEATS = 3
STOP_TIMEOUT_S = 15.0
PERIOD_S = 0.001


@pytest.fixture(scope='module')
def ros():
    with client_node('dynamics_shutdown_probe') as (node, executor):
        yield node, executor


@pytest.mark.parametrize('repeat', range(REPEATS))
@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_signal_while_streaming_stops_the_node_cleanly(ros, signum, repeat):
    node, executor = ros
    torques = []
    sub = node.create_subscription(JointState, registry.JOINT_TORQUES, torques.append, STREAM_QOS)
    pub = node.create_publisher(JointState, registry.JOINT_STATES, STREAM_QOS)
    msg = JointState(name=list(load_model().joint_names), position=[0.1] * 12,
                     velocity=[0.0] * 12)

    def feed():
        msg.header.stamp = node.get_clock().now().to_msg()
        pub.publish(msg)
        executor.spin_once(timeout_sec=PERIOD_S)

    try:
        proc = signal_while_running('hubo_dynamics.node', signum, feed, lambda: len(torques) > 200,
                                    delay=0.1 * repeat, stop_timeout=STOP_TIMEOUT_S)
    finally:
        node.destroy_publisher(pub)
        node.destroy_subscription(sub)
    assert proc.stopped_code == 0, proc.output
    assert unclean_lines(proc.output) == [], proc.output
