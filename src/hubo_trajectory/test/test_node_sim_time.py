"""Integration: with use_sim_time the node's samples follow /clock (own node process)."""

import time

from builtin_interfaces.msg import Time
from hubo_common.ros import PLAN_QOS, STREAM_QOS
from hubo_common.testing import node_process, wait_for
from hubo_common.timing import duration_to_seconds
from hubo_description import registry
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

RATE = 200.0
PERIOD = 1.0 / RATE                  # [s] of sim time between two samples
PERIOD_NS = int(round(1e9 / RATE))
STEP_NS = 10_000_000                 # sim time advanced per /clock message (two samples)
START_NS = 1000 * 10 ** 9            # sim time starts at 1000 s
N_SAMPLES = 300                      # samples checked after the warm-up
WARM_UP_SAMPLES = 10                 # samples received before the check starts
RESEND_S = 0.05                      # [s] republish the same /clock after this long unanswered


def stamp(msg):
    return duration_to_seconds(msg.header.stamp)


def stamp_ns(msg):
    return msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec


def test_use_sim_time_stamps_follow_clock():
    args = ['-p', 'use_sim_time:=true', '-p', f'rate:={RATE}']
    with node_process('hubo_trajectory.node', ros_args=args) as proc:
        context = rclpy.context.Context()
        rclpy.init(context=context)
        node = rclpy.create_node('test_sim_time', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        clock = node.create_publisher(Clock, registry.CLOCK, 10)
        states, plans = [], []
        state_sub = node.create_subscription(JointState, registry.JOINT_STATES, states.append,
                                             STREAM_QOS)
        node.create_subscription(JointTrajectory, registry.TRAJECTORY, plans.append, PLAN_QOS)
        sim_ns = START_NS

        def spin():
            executor.spin_once(timeout_sec=0.002)

        def publish_clock():
            clock.publish(Clock(clock=Time(sec=sim_ns // 10 ** 9, nanosec=sim_ns % 10 ** 9)))

        def arrived():  # the node's last sample due at sim time sim_ns was received
            return bool(states) and stamp_ns(states[-1]) > sim_ns - PERIOD_NS

        def wait_arrived(timeout):
            # The node's /clock subscription is best effort (rclpy's TimeSource): a lost /clock
            # message is sent again (the same time: no new sample, no clock jump).
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline:
                publish_clock()
                if wait_for(arrived, RESEND_S, spin):
                    return True
            return arrived()

        try:
            # Both ends matched, as far as this process can see: the node's /joint_states
            # writer matched our reader, and our /clock writer matched the node's reader.
            assert wait_for(lambda: state_sub.get_publisher_count() > 0
                            and clock.get_subscription_count() > 0, 30.0, spin), \
                'the node did not match /joint_states and /clock'
            # Warm-up: advance sim time until samples arrive, which proves both directions of
            # both topics matched. The first samples may be missing (published before the node's
            # writer matched our reader, or skipped by our volatile reader when it matched).
            deadline = time.monotonic() + 30.0
            while time.monotonic() < deadline and len(states) < WARM_UP_SAMPLES:
                sim_ns += STEP_NS  # 10 ms of sim time per 10 ms of wall time
                publish_clock()
                end = time.monotonic() + 0.01
                while time.monotonic() < end:
                    spin()
            assert len(states) >= WARM_UP_SAMPLES, 'no /joint_states'
            # Freeze sim time until the sample due at the last published time arrived: nothing
            # else is in flight then, and every later sample was published on a matched link.
            assert wait_arrived(10.0), f'no sample for sim time {sim_ns * 1e-9:.3f} s'
            last_warm_up = stamp(states[-1])
            states.clear()
            # The check: advance sim time in lock-step with the node (next step once the
            # samples of this one arrived), so it never has to catch up on a stall.
            deadline = time.monotonic() + 60.0
            while time.monotonic() < deadline and len(states) < N_SAMPLES:
                sim_ns += STEP_NS
                assert wait_arrived(max(0.0, deadline - time.monotonic())), \
                    f'no sample for sim time {sim_ns * 1e-9:.3f} s'
            assert wait_for(lambda: plans, 10.0, spin), 'no /hubo/trajectory'
            assert proc.poll() is None, 'node died'
        finally:
            executor.remove_node(node)
            node.destroy_node()
            rclpy.try_shutdown(context=context)
    assert len(states) >= N_SAMPLES, proc.output
    stamps = np.array([last_warm_up] + [stamp(m) for m in states])
    assert np.all(stamps >= 1000.0)
    assert np.allclose(np.diff(stamps), PERIOD, atol=1e-6), np.diff(stamps)  # the grid, sim time
    assert plans and stamp(plans[0]) >= 1000.0
