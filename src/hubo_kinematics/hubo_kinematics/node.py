"""
ROS 2 node ``hubo_kinematics``: forward and inverse kinematics of the HUBO FX-1 legs as services.

Services:
    ``/hubo/compute_fk`` (hubo_interfaces/srv/ComputeFK): foot-tip pose and 3x6 position Jacobian
    (18 values, row-major, [m/rad]) in ``frame_id`` ('' = base_link, or dh_base).
    ``/hubo/solve_ik`` (hubo_interfaces/srv/SolveIK): joint positions for a foot-tip position,
    ``method`` '' (robust damped least squares, the default) or 'paper' (the report's open-loop
    scheme). ``success`` is true when the answer can be used: for the robust method, the target
    is reached within ``ik_tolerance`` inside the joint limits; for 'paper', the method ran
    (it is open loop by design): the message then states its honest ``position_error`` and
    whether its path leaves the joint limits. Failures (unknown leg or frame, wrong length,
    NaN/inf, seed outside the limits, target out of reach, timeout) answer ``success=false`` with
    a message saying what is wrong; for unreachable targets the best configuration found and its
    distance are returned too. The path is a JointTrajectory with the leg's six joint names
    (paper: t = k T/N; robust: solver iterates spread over ``path_duration``, a pseudo-time).

Parameters (validated; ranges in the descriptors): ``ik_tolerance`` [m], ``ik_timeout`` [s],
``ik_max_iterations``, ``paper_steps``, ``path_duration`` [s], ``rng_seed`` (each request uses a
fresh generator with this seed, so equal requests get equal answers).

Concurrency: one EventsExecutor thread, no callback groups. The solvers are CPU-bound pure Python:
under the GIL a multi-threaded executor would not serve two requests faster, and rclpy's
MultiThreadedExecutor adds latency (see PLATFORM_NOTES); concurrent clients are queued and each
request is bounded by its timeout (robust) or step count (paper). The EventsExecutor halves the
round-trip latency of the SingleThreadedExecutor here; it is spun with a finite timeout.
"""

from builtin_interfaces.msg import Duration
from geometry_msgs.msg import PoseStamped
from hubo_interfaces.srv import ComputeFK, SolveIK
import numpy as np
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from . import frames, ik
from .exceptions import InvalidRequest, KinematicsError, UnreachableTarget
from .kinematics import get_leg
from .model import load_model
from .ros_common import run_node, seconds_to_duration, SERVICE_QOS
from .scalar import scalar_leg

# name: (default, description, (min, max)); integers when the default is an int.
PARAMETERS = {
    'ik_tolerance': (ik.DEFAULT_TOL, 'robust IK position tolerance [m]', (1e-12, 1e-2)),
    'ik_timeout': (ik.DEFAULT_TIMEOUT, 'default robust IK time budget [s] (request timeout 0)',
                   (1e-3, 60.0)),
    'ik_max_iterations': (ik.DEFAULT_MAX_ITERATIONS,
                          'robust IK iteration budget over all restarts', (1, 10_000_000)),
    'paper_steps': (ik.DEFAULT_PAPER_STEPS, "steps N of the 'paper' open-loop IK", (1, 100_000)),
    'path_duration': (ik.DEFAULT_PATH_DURATION,
                      'time span [s] of the returned IK path (paper: T of its line)',
                      (1e-3, 3600.0)),
    'rng_seed': (ik.DEFAULT_RNG_SEED, 'seed of the robust IK random restarts', (0, 2 ** 31 - 1)),
}


def _descriptor(name, default, text, bounds):
    if isinstance(default, int):
        return ParameterDescriptor(name=name, description=text,
                                   type=ParameterType.PARAMETER_INTEGER,
                                   integer_range=[IntegerRange(from_value=bounds[0],
                                                               to_value=bounds[1], step=1)])
    return ParameterDescriptor(name=name, description=text, type=ParameterType.PARAMETER_DOUBLE,
                               floating_point_range=[FloatingPointRange(
                                   from_value=bounds[0], to_value=bounds[1], step=0.0)])


class KinematicsNode(Node):
    """Thin shell: messages and parameters in, core calls, messages out."""

    def __init__(self, **kwargs):
        super().__init__('hubo_kinematics', **kwargs)
        self.model = load_model()
        for name, (default, text, bounds) in PARAMETERS.items():
            self.declare_parameter(name, default, _descriptor(name, default, text, bounds))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.create_service(ComputeFK, '/hubo/compute_fk', self._guarded(self._compute_fk),
                            qos_profile=SERVICE_QOS)
        self.create_service(SolveIK, '/hubo/solve_ik', self._guarded(self._solve_ik),
                            qos_profile=SERVICE_QOS)
        self.get_logger().info('serving /hubo/compute_fk and /hubo/solve_ik')

    def _guarded(self, callback):
        """Wrap a service callback: an unexpected error answers success=false, never kills."""
        def wrapper(request, response):
            try:
                return callback(request, response)
            except Exception as exc:  # noqa: B902 - the node must never die on a request
                self.get_logger().error(f'internal error: {exc!r}')
                response.success, response.message = False, f'internal error: {exc!r}'
                return response
        return wrapper

    def _param(self, name):
        return self.get_parameter(name).value

    def _on_set_parameters(self, params):
        for p in params:
            if p.name not in PARAMETERS:
                continue
            default, _, (lo, hi) = PARAMETERS[p.name]
            value = p.value
            kind = int if isinstance(default, int) else float
            if isinstance(value, bool) or not isinstance(value, (int, float)) or (
                    kind is int and not isinstance(value, int)):
                return SetParametersResult(successful=False,
                                           reason=f'{p.name} must be {kind.__name__}')
            if not (np.isfinite(value) and lo <= value <= hi):
                return SetParametersResult(successful=False,
                                           reason=f'{p.name}={value} not in [{lo}, {hi}]')
        return SetParametersResult(successful=True)

    def _compute_fk(self, request, response):
        try:
            leg = get_leg(request.leg, self.model)
            q = _joint_vector(request.joint_positions, 'joint_positions')
            frame = frames.check_frame(request.frame_id)
            T_dh, J_dh = scalar_leg(leg).pose_and_jacobian(q)
            T = frames.transform_from_dh_base(T_dh, frame, self.model)
            J = frames.jacobian_from_dh_base(J_dh, frame, self.model)
        except KinematicsError as exc:
            response.success, response.message = False, str(exc)
            return response
        response.foot_pose = self._pose(T, frame)
        response.jacobian = [float(v) for v in J.reshape(-1)]
        response.success = True
        response.message = f'{leg.name} foot at {_fmt(T[:3, 3])} m in {frame}'
        return response

    def _solve_ik(self, request, response):
        try:
            leg = get_leg(request.leg, self.model)
            frame = frames.check_frame(request.target.header.frame_id)
            p = request.target.point
            target = frames.point_to_dh_base([p.x, p.y, p.z], frame, self.model)
            seed = (_joint_vector(request.seed, 'seed') if len(request.seed) else None)
            timeout = float(request.timeout)
            if not np.isfinite(timeout) or timeout < 0.0:
                raise InvalidRequest(f'timeout must be >= 0 s (0 = default), got {timeout}')
            result = ik.solve_ik(
                leg, target, seed=seed, method=request.method,
                tol=self._param('ik_tolerance'), timeout=timeout or self._param('ik_timeout'),
                max_iterations=self._param('ik_max_iterations'),
                paper_steps=self._param('paper_steps'), rng=self._param('rng_seed'),
                path_duration=self._param('path_duration'), model=self.model)
            response.success = True
            response.message = _summary(result)
        except UnreachableTarget as exc:
            result = exc.result
            response.success, response.message = False, str(exc)
            response.position_error = float(exc.position_error)
        except KinematicsError as exc:
            response.success, response.message = False, str(exc)
            return response
        if result is not None:
            response.joint_positions = [float(v) for v in result.q]
            response.position_error = float(result.position_error)
            response.path = self._path(leg, result)
        return response

    def _pose(self, T, frame):
        msg = PoseStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = frame
        pos = msg.pose.position
        pos.x, pos.y, pos.z = (float(v) for v in T[:3, 3])
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = (float(v) for v in frames.quaternion_from_matrix(T[:3, :3]))
        return msg

    def _path(self, leg, result):
        traj = JointTrajectory()
        traj.joint_names = list(leg.joint_names)
        traj.points = [
            JointTrajectoryPoint(positions=[float(v) for v in q],
                                 time_from_start=seconds_to_duration(float(t), Duration))
            for q, t in zip(result.path, result.time)]
        return traj


def _joint_vector(values, name):
    q = np.array(values, dtype=float)
    if q.shape != (6,):
        raise InvalidRequest(f'{name} must have 6 values (DH order), got {len(values)}')
    if not np.all(np.isfinite(q)):
        raise InvalidRequest(f'{name} contains NaN or inf')
    return q


def _fmt(v):
    return '(' + ', '.join(f'{x:.6f}' for x in v) + ')'


def _summary(result):
    text = (f'{result.method}: position error {result.position_error:.3e} m after '
            f'{result.iterations} iterations')
    if result.method == ik.METHOD_ROBUST:
        return text + f', {result.restarts} restarts, {result.solve_time * 1e3:.2f} ms'
    limits = 'stays inside' if result.within_limits else 'LEAVES'
    return text + f' (open loop, not corrected); its path {limits} the joint limits'


def main(args=None):
    """Console script ``kinematics_node``."""
    run_node(KinematicsNode, args=args, executor_factory=EventsExecutor)


if __name__ == '__main__':
    main()
