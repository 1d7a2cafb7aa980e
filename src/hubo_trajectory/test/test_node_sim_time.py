"""Integration: with use_sim_time the node's samples follow /clock (own node process)."""

import time

from builtin_interfaces.msg import Time
from hubo_kinematics.ros_common import duration_to_seconds, PLAN_QOS, STREAM_QOS
from hubo_kinematics.testing import node_process
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

RATE = 200.0


def stamp(msg):
    return duration_to_seconds(msg.header.stamp)


def test_use_sim_time_stamps_follow_clock():
    args = ['-p', 'use_sim_time:=true', '-p', f'rate:={RATE}']
    with node_process('hubo_trajectory.node', ros_args=args) as proc:
        context = rclpy.context.Context()
        rclpy.init(context=context)
        node = rclpy.create_node('test_sim_time', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        clock = node.create_publisher(Clock, '/clock', 10)
        states, plans = [], []
        node.create_subscription(JointState, '/joint_states', states.append, STREAM_QOS)
        node.create_subscription(JointTrajectory, '/hubo/trajectory', plans.append, PLAN_QOS)
        sim_ns = 1000 * 10 ** 9
        try:
            deadline = time.monotonic() + 30.0
            while time.monotonic() < deadline and len(states) < 300:
                sim_ns += 10_000_000  # 10 ms of sim time per 10 ms of wall time
                clock.publish(Clock(clock=Time(sec=sim_ns // 10 ** 9, nanosec=sim_ns % 10 ** 9)))
                end = time.monotonic() + 0.01
                while time.monotonic() < end:
                    executor.spin_once(timeout_sec=0.002)
            assert proc.poll() is None, 'node died'
        finally:
            executor.remove_node(node)
            node.destroy_node()
            rclpy.try_shutdown(context=context)
    assert len(states) >= 300, proc.output
    stamps = np.array([stamp(m) for m in states])
    assert np.all(stamps >= 1000.0)
    assert np.allclose(np.diff(stamps), 1.0 / RATE, atol=1e-6)  # the grid, in sim time
    assert plans and stamp(plans[0]) >= 1000.0
