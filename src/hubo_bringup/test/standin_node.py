#!/usr/bin/env python3
"""
A stand-in for a suite node in the bringup tests: publishes like the real nodes, tiny.

Usage: ``python standin_node.py ROLE [--ros-args ...]`` or ``python -m standin_node --ros-args
-r __node:=hubo_ROLE ...`` (the role from the node name, as hubo-bringup starts it). Roles:

- ``trajectory``: ``/joint_states`` (12 joints, 200 Hz), a transient-local ``/hubo/trajectory``
  plan and the ``/hubo/play_motion`` service;
- ``dynamics``: ``/hubo/joint_torques``;
- ``balance``: ``/hubo/balance`` and ``/hubo/loaded_torques``;
- ``vibration``: ``/hubo/vibration/state``, ``open_loop`` and the disturbance service;
- ``kinematics``: the two kinematics services;
- ``crash``: prints a line and exits 3 after ``CRASH_AFTER`` seconds.
"""

import os
import sys
import time

from hubo_description import registry


def main(placeholder=None):
    """Run the stand-in role given as first argument (``placeholder``: as ``run_node``'s)."""
    args = sys.argv[1:]
    remap = [a for a in args if a.startswith('__node:=hubo_')]
    role = remap[0].split(':=hubo_', 1)[1] if remap else args[0]
    if role == 'crash':
        print('standin crash: starting', flush=True)
        time.sleep(float(os.environ.get('CRASH_AFTER', '0.1')))
        print('standin crash: exiting with 3', flush=True)
        sys.exit(3)
    if role == 'sleeper':
        print('standin sleeper: up', flush=True)
        while True:
            time.sleep(0.05)

    from hubo_common.ros import PLAN_QOS, run_node, STREAM_QOS
    from hubo_interfaces.msg import Balance
    from hubo_interfaces.srv import ComputeFK, InjectDisturbance, PlayMotion, SolveIK
    import rclpy.node
    from sensor_msgs.msg import JointState
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    joints = ('hip_yaw', 'hip_roll', 'hip_pitch', 'knee_pitch', 'ankle_pitch', 'ankle_roll')
    names = [f'{s}_{j}' for s in 'lr' for j in joints]

    class Standin(rclpy.node.Node):
        def __init__(self, **kwargs):
            super().__init__('hubo_' + role, **kwargs)
            self.t0 = time.monotonic()
            if role == 'trajectory':
                self.js = self.create_publisher(JointState, registry.JOINT_STATES, STREAM_QOS)
                self.plan = self.create_publisher(JointTrajectory, registry.TRAJECTORY, PLAN_QOS)
                self.create_service(PlayMotion, registry.PLAY_MOTION, self.play)
                self.create_timer(0.005, self.tick)
                self.publish_plan()
            elif role == 'dynamics':
                self.tq = self.create_publisher(JointState, registry.JOINT_TORQUES, STREAM_QOS)
                self.create_timer(0.005, self.tick)
            elif role == 'balance':
                self.bal = self.create_publisher(Balance, registry.BALANCE, STREAM_QOS)
                self.tq = self.create_publisher(JointState, registry.LOADED_TORQUES, STREAM_QOS)
                self.create_timer(0.005, self.tick)
            elif role == 'vibration':
                self.vs = self.create_publisher(JointState, registry.VIBRATION_STATE, STREAM_QOS)
                self.vo = self.create_publisher(JointState, registry.VIBRATION_OPEN_LOOP,
                                                STREAM_QOS)
                self.create_service(InjectDisturbance, registry.INJECT_DISTURBANCE,
                                    lambda req, res: res)
                self.create_timer(0.01, self.tick)
            elif role == 'kinematics':
                self.create_service(ComputeFK, registry.COMPUTE_FK, lambda req, res: res)
                self.create_service(SolveIK, registry.SOLVE_IK, lambda req, res: res)
            self.get_logger().info(f'standin {role} up')

        def publish_plan(self, motion='walk'):
            msg = JointTrajectory(joint_names=names)
            msg.header.stamp = self.get_clock().now().to_msg()
            msg.header.frame_id = motion
            for k in range(3):
                pt = JointTrajectoryPoint(positions=[0.1 * k] * 12, velocities=[0.0] * 12,
                                          accelerations=[0.0] * 12)
                pt.time_from_start.sec = k
                msg.points.append(pt)
            self.plan.publish(msg)

        def play(self, req, res):
            self.publish_plan(req.motion)
            res.success, res.message, res.duration = True, 'ok', 2.0
            return res

        def tick(self):
            msg = JointState(name=names)
            msg.header.stamp = self.get_clock().now().to_msg()
            t = time.monotonic() - self.t0
            if role == 'trajectory':
                msg.position = [0.01 * t] * 12
                msg.velocity = [0.01] * 12
                self.js.publish(msg)
            elif role in ('dynamics', 'balance'):
                msg.effort = [t] * 12
                self.tq.publish(msg)
                if role == 'balance':
                    self.bal.publish(Balance(header=msg.header))
            elif role == 'vibration':
                msg.name = ['l_hip_roll', 'l_hip_pitch']
                msg.position = [0.0, 0.0]
                msg.velocity = [0.0, 0.0]
                self.vs.publish(msg)
                self.vo.publish(msg)

    run_node(Standin, args=sys.argv[1:], placeholder=placeholder)


if __name__ == '__main__':
    main()
