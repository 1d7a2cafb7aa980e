"""Integration: the node as a real process, both services and the CLI over DDS."""

import math
import subprocess
import sys
import time

from geometry_msgs.msg import PointStamped
from hubo_common.ros import DESCRIPTION_QOS
from hubo_common.testing import child_env, node_process, wait_for
from hubo_description import frames, registry
from hubo_description.model import load_model
from hubo_description.urdf import robot_urdf
from hubo_interfaces.srv import ComputeFK, SolveIK
from hubo_kinematics.ik import solve_ik
from hubo_kinematics.kinematics import forward_kinematics, position_jacobian
import numpy as np
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import String

CALL_TIMEOUT = 20.0
Q = [0.1, -0.2, -0.4, 0.9, -0.3, 0.1]


@pytest.fixture(scope='module')
def ros():
    with node_process('hubo_kinematics.node') as proc:
        context = rclpy.context.Context()
        rclpy.init(context=context)
        node = rclpy.create_node('test_hubo_kinematics', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        clients = {
            'fk': node.create_client(ComputeFK, registry.COMPUTE_FK),
            'ik': node.create_client(SolveIK, registry.SOLVE_IK),
            'param': node.create_client(SetParameters, '/hubo_kinematics/set_parameters'),
        }
        try:
            for client in clients.values():
                assert client.wait_for_service(timeout_sec=30.0), 'node did not come up'

            def call(name, request):
                future = clients[name].call_async(request)
                deadline = time.monotonic() + CALL_TIMEOUT
                while not future.done() and time.monotonic() < deadline:
                    executor.spin_once(timeout_sec=0.05)
                assert future.done(), f'{name} did not answer'
                assert proc.poll() is None, 'node died'
                return future.result()
            call.node, call.executor = node, executor
            yield call
        finally:
            executor.remove_node(node)
            node.destroy_node()
            rclpy.try_shutdown(context=context)
    assert proc.returncode in (0, -15), proc.output


def fk_request(leg='left', q=Q, frame=''):
    return ComputeFK.Request(leg=leg, joint_positions=list(q), frame_id=frame)


def ik_request(leg='right', xyz=(-0.1, -0.1, -1.1), frame='dh_base', seed=(), method='',
               timeout=0.0):
    target = PointStamped()
    target.header.frame_id = frame
    target.point.x, target.point.y, target.point.z = (float(v) for v in xyz)
    return SolveIK.Request(leg=leg, target=target, seed=list(seed), method=method,
                           timeout=timeout)


@pytest.mark.parametrize('frame', ['', 'base_link', 'dh_base'])
def test_compute_fk(ros, frame):
    resp = ros('fk', fk_request('left', Q, frame))
    assert resp.success, resp.message
    T = frames.transform_from_dh_base(forward_kinematics('left', Q), frame)
    pose = resp.foot_pose.pose
    assert resp.foot_pose.header.frame_id == (frame or 'base_link')
    np.testing.assert_allclose([pose.position.x, pose.position.y, pose.position.z], T[:3, 3],
                               atol=1e-12)
    o = pose.orientation
    np.testing.assert_allclose(frames.matrix_from_quaternion([o.x, o.y, o.z, o.w]), T[:3, :3],
                               atol=1e-12)
    J = frames.jacobian_from_dh_base(position_jacobian('left', Q), frame)
    np.testing.assert_allclose(np.reshape(resp.jacobian, (3, 6)), J, atol=1e-12)


@pytest.mark.parametrize('request_kwargs, match', [
    ({'leg': 'middle'}, 'unknown leg'),
    ({'q': [0.0] * 5}, '6 values'),
    ({'q': [0.0, 0.0, math.nan, 0.0, 0.0, 0.0]}, 'NaN'),
    ({'q': [0.0, 0.0, math.inf, 0.0, 0.0, 0.0]}, 'NaN or inf'),
    ({'frame': 'map'}, 'unknown frame'),
])
def test_compute_fk_bad_requests(ros, request_kwargs, match):
    resp = ros('fk', fk_request(**request_kwargs))
    assert not resp.success and match in resp.message


@pytest.mark.parametrize('leg', list(registry.LEGS))
@pytest.mark.parametrize('frame', ['', 'dh_base'])
def test_solve_ik_round_trip(ros, leg, frame):
    q = np.array(Q) * ([-1, -1, 1, 1, 1, -1] if leg == 'left' else 1)
    target = frames.point_from_dh_base(forward_kinematics(leg, q)[:3, 3], frame)
    resp = ros('ik', ik_request(leg, target, frame))
    assert resp.success, resp.message
    sol = np.array(resp.joint_positions)
    reached = frames.point_from_dh_base(forward_kinematics(leg, sol)[:3, 3], frame)
    assert np.linalg.norm(reached - target) < 1e-6
    assert resp.position_error < 1e-6
    assert load_model().leg(leg).within_limits(sol)
    path = resp.path
    assert list(path.joint_names) == list(load_model().leg(leg).joint_names)
    np.testing.assert_allclose(path.points[-1].positions, sol)
    times = [p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in path.points]
    assert np.all(np.diff(times) > 0)


def test_solve_ik_paper_on_the_report_demo(ros):
    q0 = solve_ik('right', [-0.125, 0.23, -1.21]).q
    resp = ros('ik', ik_request('right', (-0.5, -0.6, -0.5), 'dh_base', q0, 'paper'))
    local = solve_ik('right', [-0.5, -0.6, -0.5], seed=q0, method='paper')
    assert resp.success, resp.message
    assert 'LEAVES the joint limits' in resp.message
    assert resp.position_error == pytest.approx(local.position_error, rel=1e-9)
    assert len(resp.path.points) == 1001
    t_end = resp.path.points[-1].time_from_start
    assert t_end.sec + 1e-9 * t_end.nanosec == pytest.approx(1.0)


@pytest.mark.parametrize('request_kwargs, match', [
    ({'leg': 'middle'}, 'unknown leg'),
    ({'seed': [0.0] * 5}, '6 values'),
    ({'xyz': (math.nan, 0.0, -1.0)}, 'NaN'),
    ({'seed': [0.0, 0.0, 0.0, math.inf, 0.0, 0.0]}, 'NaN or inf'),
    ({'frame': 'world'}, 'unknown frame'),
    ({'xyz': (0.0, 0.0, -3.0)}, 'out of reach'),
    ({'seed': [0.0, 0.0, 0.0, -0.5, 0.0, 0.0]}, 'seed outside the joint limits'),
    ({'method': 'magic'}, 'unknown method'),
    ({'timeout': -1.0}, 'timeout'),
    ({'xyz': (-0.125, 0.0, 1.2), 'timeout': 0.002}, 'IK timeout after 0.002 s'),
])
def test_solve_ik_bad_requests(ros, request_kwargs, match):
    resp = ros('ik', ik_request(**request_kwargs))
    assert not resp.success and match in resp.message, resp.message


def test_unreachable_reports_the_best_attempt(ros):
    resp = ros('ik', ik_request(xyz=(-0.125, 0.0, 1.2), timeout=0.2))
    assert not resp.success
    assert len(resp.joint_positions) == 6 and resp.position_error > 1e-3
    assert load_model().leg('right').within_limits(resp.joint_positions)


def _set(ros, name, value, kind):
    field = {ParameterType.PARAMETER_DOUBLE: 'double_value',
             ParameterType.PARAMETER_INTEGER: 'integer_value',
             ParameterType.PARAMETER_STRING: 'string_value'}[kind]
    pv = ParameterValue(type=kind, **{field: value})
    return ros('param', SetParameters.Request(parameters=[Parameter(name=name, value=pv)]))


def test_parameters_are_validated(ros):
    double, integer = ParameterType.PARAMETER_DOUBLE, ParameterType.PARAMETER_INTEGER
    assert not _set(ros, 'ik_tolerance', -1.0, double).results[0].successful
    assert not _set(ros, 'ik_max_iterations', 0, integer).results[0].successful
    assert not _set(ros, 'ik_tolerance', 'tight', ParameterType.PARAMETER_STRING) \
        .results[0].successful
    assert _set(ros, 'paper_steps', 100, integer).results[0].successful
    q0 = solve_ik('right', [-0.125, 0.23, -1.21]).q
    resp = ros('ik', ik_request('right', (-0.5, -0.6, -0.5), 'dh_base', q0, 'paper'))
    assert len(resp.path.points) == 101
    assert _set(ros, 'paper_steps', 1000, integer).results[0].successful


def test_cli_against_the_node(ros):
    cmd = [sys.executable, '-m', 'hubo_kinematics.cli']
    env = child_env('hubo_kinematics.cli')
    out = subprocess.run(cmd + ['fk', 'left', '0', '0', '0', '0.5', '-0.5', '0'], env=env,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert 'success: true' in out.stdout and 'frame_id: base_link' in out.stdout
    out = subprocess.run(cmd + ['ik', 'right', '-0.1', '-0.1', '-1.1', '--frame', 'dh_base'],
                         env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert 'success: true' in out.stdout and 'joint_positions:' in out.stdout
    out = subprocess.run(cmd + ['fk', 'middle', '0', '0', '0', '0', '0', '0'], env=env,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 1 and 'unknown leg' in out.stdout


def test_robot_description_is_latched_for_a_late_subscriber(ros):
    # Subscribed long after the node published it: transient local, as robot_state_publisher.
    received = []
    sub = ros.node.create_subscription(String, registry.ROBOT_DESCRIPTION, received.append,
                                       DESCRIPTION_QOS)
    try:
        assert wait_for(lambda: received, 20.0,
                        spin=lambda: ros.executor.spin_once(timeout_sec=0.05)), \
            'no /robot_description'
    finally:
        ros.node.destroy_subscription(sub)
    assert received[0].data == robot_urdf()
