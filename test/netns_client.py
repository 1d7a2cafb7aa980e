#!/usr/bin/env python3
"""
Client of the across-hosts test (test_across_hosts.py), run inside network namespace B.

Calls ``/hubo/solve_ik`` and ``/hubo/compute_fk`` (served by the kinematics node in namespace
A), starts the ``swing`` motion (``--play``) on the local trajectory node, then
listens to ``/joint_states`` (published here, in B) and ``/hubo/joint_torques`` (published by the
dynamics node in A from the joint states it received across the link) for ``--listen`` seconds.
Prints one line ``RESULT <json>`` with what it saw, and exits 0 (the test judges the result).
"""

import argparse
import json
import math
import sys
import time

from hubo_description import registry

# Foot-tip target [m] in base_link for the right leg (x forward, y left, z up): reachable.
IK_TARGET = (0.05, -0.125, -1.2)


def stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def call(executor, client, request, timeout):
    future = client.call_async(request)
    deadline = time.monotonic() + timeout
    while not future.done() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    return future.result() if future.done() else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--listen', type=float, default=5.0, help='[s] listening time')
    parser.add_argument('--timeout', type=float, default=30.0, help='[s] discovery bound')
    parser.add_argument('--play', default='swing',
                        help='motion to start (looping) before listening; "" starts none')
    args = parser.parse_args()

    from hubo_common.ros import STREAM_QOS
    from hubo_interfaces.srv import ComputeFK, PlayMotion, SolveIK
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState

    rclpy.init()
    node = rclpy.create_node('netns_client')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    out = {'ik_success': False, 'fk_success': False, 'fk_distance': None, 'play': None,
           'joint_states': 0, 'torques': 0, 'torques_matched': 0, 'torque_position_match': 0,
           'torque_bad': 0, 'torque_max_abs': 0.0, 'first_torque_s': None}
    states, torques = {}, []
    t0 = time.monotonic()
    try:
        ik = node.create_client(SolveIK, registry.SOLVE_IK)
        fk = node.create_client(ComputeFK, registry.COMPUTE_FK)
        play = node.create_client(PlayMotion, registry.PLAY_MOTION)
        for name, client in (('solve_ik', ik), ('compute_fk', fk), ('play_motion', play)):
            ready = client.wait_for_service(timeout_sec=args.timeout)
            out[f'{name}_found_s'] = round(time.monotonic() - t0, 3) if ready else None
        if out['solve_ik_found_s'] is not None:
            request = SolveIK.Request(leg='right')
            request.target.header.frame_id = 'base_link'
            p = request.target.point
            p.x, p.y, p.z = IK_TARGET
            answer = call(executor, ik, request, 10.0)
            out['ik_success'] = bool(answer and answer.success)
            out['ik_message'] = answer.message if answer else 'no answer'
            if out['ik_success'] and out['compute_fk_found_s'] is not None:
                back = call(executor, fk, ComputeFK.Request(
                    leg='right', joint_positions=list(answer.joint_positions),
                    frame_id='base_link'), 10.0)
                out['fk_success'] = bool(back and back.success)
                if out['fk_success']:
                    q = back.foot_pose.pose.position
                    out['fk_distance'] = math.dist((q.x, q.y, q.z), IK_TARGET)

        node.create_subscription(
            JointState, registry.JOINT_STATES,
            lambda msg: states.__setitem__(stamp_ns(msg), list(msg.position)), STREAM_QOS)
        node.create_subscription(JointState, registry.JOINT_TORQUES, torques.append, STREAM_QOS)
        if args.play and out['play_motion_found_s'] is not None:
            answer = call(executor, play, PlayMotion.Request(motion=args.play, loop=True,
                                                             speed=1.0), 10.0)
            out['play'] = answer.message if answer else 'no answer'
        listen_end = time.monotonic() + args.listen
        while time.monotonic() < listen_end:
            executor.spin_once(timeout_sec=0.05)
            if torques and out['first_torque_s'] is None:
                out['first_torque_s'] = round(time.monotonic() - t0, 3)
        for _ in range(20):      # the last torques of samples already seen
            executor.spin_once(timeout_sec=0.05)
    finally:
        out['joint_states'] = len(states)
        out['torques'] = len(torques)
        for msg in torques:
            effort = list(msg.effort)
            if len(effort) != 12 or not all(math.isfinite(v) for v in effort):
                out['torque_bad'] += 1
                continue
            out['torque_max_abs'] = max(out['torque_max_abs'], max(abs(v) for v in effort))
            sample = states.get(stamp_ns(msg))
            if sample is not None:
                out['torques_matched'] += 1
                out['torque_position_match'] += int(sample == list(msg.position))
        stamps = sorted(stamp_ns(msg) for msg in torques)
        if len(stamps) > 1:
            out['torque_span_s'] = (stamps[-1] - stamps[0]) * 1e-9
            out['torque_max_gap_s'] = max(b - a for a, b in zip(stamps, stamps[1:])) * 1e-9
        if len(states) > 1:
            out['state_span_s'] = (max(states) - min(states)) * 1e-9
        # Torques of samples this client saw published (its own subscription matched late too).
        out['torques_in_state_window'] = sum(
            1 for t in stamps if states and min(states) <= t <= max(states))
        print('RESULT ' + json.dumps(out), flush=True)
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
