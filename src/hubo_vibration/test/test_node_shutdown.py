"""
The node as a process stops cleanly on SIGINT and on SIGTERM while its loop streams.

The loop runs at 1 kHz and publishes /hubo/vibration/state and /hubo/vibration/open_loop at
1 kHz here (``publish_rate``), fed /joint_states by this test; the signal comes while it streams.
Clean: exit code 0, no output line with 'FATAL', 'Traceback' or 'Exception in'
(hubo_common.shutdown.UNCLEAN_MARKS), and the loop statistics printed as the node is
destroyed. The failure was intermittent (the timer callback published after rclpy's signal
handler had shut the context down; the EventsExecutor logged it as FATAL), so every signal is
tried REPEATS times.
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
PERIOD_S = 0.005


@pytest.fixture(scope='module')
def ros():
    with client_node('vibration_shutdown_probe') as (node, executor):
        yield node, executor


@pytest.mark.parametrize('repeat', range(REPEATS))
@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_signal_while_streaming_stops_the_node_cleanly(ros, signum, repeat):
    node, executor = ros
    states = []
    sub = node.create_subscription(JointState, registry.VIBRATION_STATE, states.append,
                                   STREAM_QOS)
    pub = node.create_publisher(JointState, registry.JOINT_STATES, STREAM_QOS)
    msg = JointState(name=list(load_model().joint_names), position=[0.1] * 12)

    def feed():
        msg.header.stamp = node.get_clock().now().to_msg()
        pub.publish(msg)
        executor.spin_once(timeout_sec=PERIOD_S)

    try:
        proc = signal_while_running('hubo_vibration.node', signum, feed, lambda: len(states) > 200,
                                    ros_args=['-p', 'publish_rate:=1000.0'], delay=0.1 * repeat,
                                    stop_timeout=STOP_TIMEOUT_S)
    finally:
        node.destroy_publisher(pub)
        node.destroy_subscription(sub)
    assert proc.stopped_code == 0, proc.output
    assert unclean_lines(proc.output) == [], proc.output
    assert 'loop stats: steps=' in proc.output, proc.output
