"""Integration: the node as a process; play_motion, /joint_states and /hubo/trajectory."""

import math
import time

from hubo_common.ros import PLAN_QOS, STREAM_QOS
from hubo_common.testing import node_process, wait_for
from hubo_common.timing import duration_to_seconds
from hubo_description import registry
from hubo_description.model import load_model
from hubo_trajectory.client import play_motion
import numpy as np
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

RATE = 200.0
NAMES = list(load_model().joint_names)
A_MAX = 200.0        # [rad/s^2] generous bound for the continuity check between two samples
PLAN_MATCH_TOL = 2e-3  # [rad] /joint_states vs linear interpolation of the published plan


def stamp(msg):
    return duration_to_seconds(msg.header.stamp)


@pytest.fixture(scope='module')
def ros():
    args = ['-p', f'rate:={RATE}', '-p', 'stand.duration:=0.5', '-p', 'kick.samples:=41',
            '-p', 'initial_motion:=stand']
    with node_process('hubo_trajectory.node', ros_args=args) as proc:
        context = rclpy.context.Context()
        rclpy.init(context=context)
        node = rclpy.create_node('test_hubo_trajectory', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        states, plans = [], []
        node.create_subscription(JointState, registry.JOINT_STATES, states.append, STREAM_QOS)
        node.create_subscription(JointTrajectory, registry.TRAJECTORY, plans.append, PLAN_QOS)
        params = node.create_client(SetParameters, '/hubo_trajectory/set_parameters')

        def spin(seconds):
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                executor.spin_once(timeout_sec=0.01)

        def wait(predicate, timeout=20.0):
            return wait_for(predicate, timeout, spin=lambda: executor.spin_once(timeout_sec=0.01))

        def play(motion, loop=False, speed=1.0):
            assert proc.poll() is None, 'node died'
            return play_motion(node, motion, loop, speed, timeout=20.0, executor=executor)

        def set_param(name, value):
            p = Parameter(name=name, value=value)
            future = params.call_async(SetParameters.Request(parameters=[p]))
            assert wait_for(future.done, 20.0, spin=lambda: executor.spin_once(timeout_sec=0.05))
            return future.result().results[0]

        try:
            assert wait_for(lambda: states and plans, 30.0,
                            spin=lambda: executor.spin_once(timeout_sec=0.05)), 'no node'
            yield {'spin': spin, 'wait': wait, 'play': play, 'states': states, 'plans': plans,
                   'set_param': set_param}
        finally:
            executor.remove_node(node)
            node.destroy_node()
            rclpy.try_shutdown(context=context)
    assert proc.returncode in (0, -15), proc.output


def check_continuous(states):
    t = np.array([stamp(m) for m in states])
    q = np.array([m.position for m in states])
    qd = np.array([m.velocity for m in states])
    dt = np.diff(t)
    assert np.all(dt > 0), 'stamps must increase'
    bound = dt[:, None] * np.maximum(np.abs(qd[:-1]), np.abs(qd[1:])) + A_MAX * dt[:, None] ** 2
    jump = np.abs(np.diff(q, axis=0)) - bound
    assert jump.max() < 1e-9, f'position jump of {jump.max():.4f} rad'


def plan_arrays(plan):
    tf = np.array([duration_to_seconds(p.time_from_start) for p in plan.points])
    q = np.array([p.positions for p in plan.points])
    return stamp(plan), tf, q


def test_plays_every_motion_smoothly_and_matches_the_plan(ros):
    ros['spin'](0.3)
    first = len(ros['states'])
    n_plans = len(ros['plans'])
    for motion, speed in (('swing', 1.0), ('kick', 2.0), ('walk', 2.0), ('stand', 1.0)):
        response = ros['play'](motion, False, speed)
        assert response.success, response.message
        assert response.duration > 0.0
        ros['spin'](0.8)  # switch mid-motion: the next one blends from position and velocity

    def last_plan_played():  # its plan and the samples up to its end have come
        if len(ros['plans']) < n_plans + 4 or not ros['states']:
            return False
        t0, tf, _ = plan_arrays(ros['plans'][n_plans + 3])
        return stamp(ros['states'][-1]) >= t0 + tf[-1]
    assert ros['wait'](last_plan_played), (len(ros['plans']) - n_plans, 'plans')
    states = ros['states'][first:]
    assert all(list(m.name) == NAMES for m in states)
    assert all(len(m.position) == 12 and len(m.velocity) == 12 for m in states)
    check_continuous(states)
    periods = np.diff([stamp(m) for m in states])
    assert 0.5 / RATE < np.median(periods) < 2.0 / RATE   # loose: timing is in bench/
    assert len(states) > 0.5 * RATE * (stamp(states[-1]) - stamp(states[0]))

    plans = ros['plans'][n_plans:]
    assert len(plans) == 4
    for k, plan in enumerate(plans):
        assert list(plan.joint_names) == NAMES
        assert all(len(p.positions) == len(p.velocities) == len(p.accelerations) == 12
                   for p in plan.points)
        t0, tf, q = plan_arrays(plan)
        assert tf[0] == 0.0 and np.all(np.diff(tf) > 0)
        t_end = stamp(plans[k + 1]) if k + 1 < len(plans) else math.inf
        mine = [m for m in states if t0 <= stamp(m) < min(t_end, t0 + tf[-1])]
        assert len(mine) > 20, (k, t0, t_end, tf[-1], stamp(states[0]), stamp(states[-1]),
                                [stamp(p) for p in plans])
        for m in mine:  # a sample of stamp t is the plan at t - header.stamp
            tau = stamp(m) - t0
            expected = [np.interp(tau, tf, q[:, j]) for j in range(12)]
            assert np.max(np.abs(np.array(m.position) - expected)) < PLAN_MATCH_TOL


def test_loop_republishes_the_body_each_pass(ros):
    n_plans = len(ros['plans'])
    response = ros['play']('walk', True, 4.0)
    assert response.success, response.message
    # The plan and two bodies (passes start after its blend or entry, then each period later).
    assert ros['wait'](lambda: len(ros['plans']) >= n_plans + 3), ros['plans'][n_plans:]
    plans = ros['plans'][n_plans:]
    assert len(plans) >= 3
    first_body = plans[1]
    body_period = duration_to_seconds(first_body.points[-1].time_from_start)
    assert body_period == pytest.approx(6 * 0.5 / 4.0, abs=1e-6)
    stamps = [stamp(p) for p in plans[1:]]
    assert np.allclose(np.diff(stamps), body_period, atol=1e-6)
    # Stand requested mid-pass: it starts where the pass ends, after the walk's exit.
    asked = len(ros['plans'])
    reply = ros['play']('stand')
    assert reply.success and 'after the walk pass' in reply.message, reply.message
    assert ros['wait'](lambda: len(ros['plans']) > asked)
    later = max(ros['plans'][asked:], key=stamp)
    t_end = stamp(later) + duration_to_seconds(later.points[-1].time_from_start)
    assert stamp(later) > stamp(plans[-1])
    assert ros['wait'](lambda: ros['states'] and stamp(ros['states'][-1]) > t_end)
    check_continuous([m for m in ros['states'] if stamp(m) >= stamp(plans[0])])
    assert np.abs(ros['states'][-1].position).max() < 1e-9          # back in stand


@pytest.mark.parametrize('motion, speed', [
    ('jump', 1.0), ('', 1.0), ('walk', 0.0), ('walk', -1.0), ('walk', float('nan')),
    ('walk', float('inf')),
])
def test_bad_requests_are_refused(ros, motion, speed):
    response = ros['play'](motion, False, speed)
    assert not response.success
    assert response.message


def test_parameters_are_validated_and_unreachable_kick_refused(ros):
    bad_rate = ros['set_param']('rate', ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                       double_value=0.0))
    assert not bad_rate.successful
    far = ros['set_param']('kick.target', ParameterValue(
        type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=[2.0, 0.0, 0.0]))
    assert far.successful, far.reason
    response = ros['play']('kick')
    assert not response.success and 'unreachable' in response.message
    n = len(ros['states'])
    assert ros['wait'](lambda: len(ros['states']) > n, 10.0), \
        'still publishing after a refused request'


def test_hubo_cli_play_subcommand(ros):
    """``hubo play`` (registered through the hubo.cli entry point) reaches the node."""
    import subprocess
    import sys

    from hubo_common.testing import child_env
    cmd = [sys.executable, '-c', 'import sys; from hubo_kinematics.cli import main; '
           'sys.exit(main(sys.argv[1:]))']
    ok = subprocess.run(cmd + ['play', 'stand'], env=child_env('hubo_trajectory.node'),
                        capture_output=True, text=True, timeout=60)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    assert 'success: true' in ok.stdout
    bad = subprocess.run(cmd + ['play', 'moonwalk'], env=child_env('hubo_trajectory.node'),
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 1, bad.stdout + bad.stderr
    assert 'success: false' in bad.stdout and 'moonwalk' in bad.stdout
