"""
Floor nodes of the streaming benches: what rclpy itself costs for a 12-joint JointState stream.

Run as the suite's stream nodes are run (``run_node`` with ``stream_executor``: the
EventsExecutor), on the suite's topics and QoS, so that a bench measures them exactly where it
measures the node they stand in for:

  relay       takes each /joint_states message (a JointState object, as rclpy delivers it by
              default) and publishes one JointState on /hubo/joint_torques: the same header,
              names, positions and velocities, effort = position. The shape of hubo_dynamics,
              without the dynamics: the floor of ``bench/dynamics`` and ``bench/load_streaming``.
  publisher   a timer at ``--rate`` Hz that fills one JointState of the 12 suite joints (stamp,
              positions and velocities from a sine) and publishes it on /joint_states: the shape
              of hubo_trajectory, without the plan: the floor of ``bench/trajectory``.

Usage (the benches start it): ``python -m _floor_streams relay|publisher [--rate HZ]`` with
``bench/`` and the source tree on PYTHONPATH.
"""

import argparse
import math

from hubo_common.ros import run_node, stream_executor, STREAM_QOS
from hubo_common.timing import NS_PER_S
from hubo_description import registry
from hubo_description.model import load_model
from rclpy.node import Node
from sensor_msgs.msg import JointState


class RelayNode(Node):
    """One JointState in, one JointState out."""

    def __init__(self, **kwargs):
        super().__init__('bench_floor_relay', **kwargs)
        self.pub = self.create_publisher(JointState, registry.JOINT_TORQUES, STREAM_QOS)
        self.create_subscription(JointState, registry.JOINT_STATES, self.on_state, STREAM_QOS)

    def on_state(self, msg):
        out = JointState(header=msg.header, name=msg.name, position=msg.position,
                         velocity=msg.velocity, effort=msg.position)
        self.pub.publish(out)


class PublisherNode(Node):
    """A JointState of the 12 suite joints, filled and published by a timer."""

    def __init__(self, rate, **kwargs):
        super().__init__('bench_floor_publisher', **kwargs)
        self.names = list(load_model().joint_names)
        self.pub = self.create_publisher(JointState, registry.JOINT_STATES, STREAM_QOS)
        self.create_timer(1.0 / rate, self.on_timer)

    def on_timer(self):
        now = self.get_clock().now().nanoseconds
        phase = now * 1e-9
        msg = JointState(name=self.names,
                         position=[math.sin(phase + k) for k in range(len(self.names))],
                         velocity=[math.cos(phase + k) for k in range(len(self.names))])
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(now, NS_PER_S)
        self.pub.publish(msg)


def main():
    """Run the floor node named on the command line until SIGINT/SIGTERM."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('kind', choices=('relay', 'publisher'))
    parser.add_argument('--rate', type=float, default=1000.0)
    args, ros_args = parser.parse_known_args()
    if args.kind == 'relay':
        factory = RelayNode
    else:
        def factory(**kwargs):
            return PublisherNode(args.rate, **kwargs)
    run_node(factory, args=ros_args, executor_factory=stream_executor)


if __name__ == '__main__':
    main()
