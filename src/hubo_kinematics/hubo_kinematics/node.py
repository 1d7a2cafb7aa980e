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

Per request, the shell does no numpy and no parameter lookups: the scalar kinematics
(:mod:`hubo_kinematics.scalar`) and the scalar frame changes of :mod:`hubo_description.frames`
(the same numbers as the array functions), parameter values kept current by a callback, and
the response's own messages filled in place (``bench/load_services --single`` compares the round
trips with a trivial service's and with the same answers replayed by a server that computes
nothing).
"""

import math

from hubo_common.ros import duration_parts, NS_PER_S, run_node, SERVICE_QOS
from hubo_description import frames, registry
from hubo_description.model import load_model
from hubo_description.registry import FRAME_BASE_LINK, FRAME_DH_BASE
from hubo_interfaces.srv import ComputeFK, SolveIK
import numpy as np
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from trajectory_msgs.msg import JointTrajectoryPoint

from . import ik
from .exceptions import IKTimeout, InvalidRequest, KinematicsError, UnreachableTarget
from .kinematics import get_leg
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
        # dh_base -> frame as floats, for the scalar per-request code (no numpy per call).
        self._frames = frame_transforms(self.model)
        for name, (default, text, bounds) in PARAMETERS.items():
            self.declare_parameter(name, default, _descriptor(name, default, text, bounds))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        # The values used per request, kept current here (no parameter lookups per call).
        self._params = {}
        self._cache_parameters()
        self.add_post_set_parameters_callback(self._cache_parameters)
        self.create_service(ComputeFK, registry.COMPUTE_FK, self._guarded(self._compute_fk),
                            qos_profile=SERVICE_QOS)
        self.create_service(SolveIK, registry.SOLVE_IK, self._guarded(self._solve_ik),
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

    def _cache_parameters(self, changed=None):
        self._params = {name: self.get_parameter(name).value for name in PARAMETERS}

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

    def _now_ns(self):
        return self.get_clock().now().nanoseconds

    def _compute_fk(self, request, response):
        return fk_answer(request, response, self.model, self._frames, self._now_ns)

    def _solve_ik(self, request, response):
        return ik_answer(request, response, self.model, self._frames, self._params)


def frame_transforms(model):
    """``{frame: (R, t)}`` of both public frames (floats, see frames.rotation_translation)."""
    return {f: frames.rotation_translation(f, model) for f in (FRAME_BASE_LINK, FRAME_DH_BASE)}


def fk_answer(request, response, model, transforms, now_ns):
    """
    Fill ``response`` (ComputeFK.Response) for ``request`` in place; return it.

    ``transforms`` is :func:`frame_transforms` of ``model``; ``now_ns()`` gives the stamp [ns]
    of the pose. Scalar code, the twin of ``pose_and_jacobian`` + ``frames.*_from_dh_base``
    (the same numbers), and the response's own messages filled: no numpy, no new messages.
    """
    try:
        leg = get_leg(request.leg, model)
        q = _joint_vector(request.joint_positions, 'joint_positions')
        frame = frames.check_frame(request.frame_id)
        px, py, pz, cols, axes = scalar_leg(leg).pose_jac(q)
    except KinematicsError as exc:
        response.success, response.message = False, str(exc)
        return response
    R, t = transforms[frame]
    position = frames.transform_point(R, t, (px, py, pz))
    x, y, z = (frames.rotate(R, axis) for axis in axes)
    pose = response.foot_pose
    pose.header.stamp.sec, pose.header.stamp.nanosec = divmod(now_ns(), NS_PER_S)
    pose.header.frame_id = frame
    p, o = pose.pose.position, pose.pose.orientation
    p.x, p.y, p.z = position
    rotation = ((x[0], y[0], z[0]), (x[1], y[1], z[1]), (x[2], y[2], z[2]))
    o.x, o.y, o.z, o.w = frames.quaternion_xyzw(rotation)
    columns = [frames.rotate(R, c) for c in cols]
    response.jacobian = [c[row] for row in range(3) for c in columns]
    response.success = True
    response.message = f'{leg.name} foot at {_fmt(position)} m in {frame}'
    return response


def ik_answer(request, response, model, transforms, params):
    """
    Fill ``response`` (SolveIK.Response) for ``request`` in place; return it.

    ``transforms`` is :func:`frame_transforms` of ``model``, ``params`` the node's parameter
    values by name (:data:`PARAMETERS`).
    """
    try:
        leg = get_leg(request.leg, model)
        frame = frames.check_frame(request.target.header.frame_id)
        p = request.target.point
        target = frames.transform_point_back(*transforms[frame], (p.x, p.y, p.z))
        seed = (_joint_vector(request.seed, 'seed') if len(request.seed) else None)
        timeout = float(request.timeout)
        if not math.isfinite(timeout) or timeout < 0.0:
            raise InvalidRequest(f'timeout must be >= 0 s (0 = default), got {timeout}')
        result = ik.solve_ik(
            leg, target, seed=seed, method=request.method, tol=params['ik_tolerance'],
            timeout=timeout or params['ik_timeout'], max_iterations=params['ik_max_iterations'],
            paper_steps=params['paper_steps'], rng=params['rng_seed'],
            path_duration=params['path_duration'], model=model)
        response.success = True
        response.message = _summary(result)
    except (UnreachableTarget, IKTimeout) as exc:
        result = exc.result
        response.success, response.message = False, str(exc)
        response.position_error = float(exc.position_error)
    except KinematicsError as exc:
        response.success, response.message = False, str(exc)
        return response
    if result is not None:
        response.joint_positions = result.q.tolist()
        response.position_error = float(result.position_error)
        _fill_path(response.path, leg, result)
    return response


def _fill_path(traj, leg, result):
    """Fill JointTrajectory ``traj`` in place with the IK path of ``result`` (the leg's joints)."""
    traj.joint_names = list(leg.joint_names)
    points = []
    for q, t in zip(result.path.tolist(), result.time.tolist()):
        point = JointTrajectoryPoint(positions=q)
        stamp = point.time_from_start
        stamp.sec, stamp.nanosec = duration_parts(t)
        points.append(point)
    traj.points = points


def _joint_vector(values, name):
    """Return the 6 joint values of a request field as floats (a list); InvalidRequest."""
    if len(values) != 6:
        raise InvalidRequest(f'{name} must have 6 values (DH order), got {len(values)}')
    q = [float(v) for v in values]
    if not all(map(math.isfinite, q)):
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


def main(args=None, placeholder=None):
    """Console script ``kinematics_node`` (``placeholder``: as ``hubo_common.ros.run_node``'s)."""
    run_node(KinematicsNode, args=args, executor_factory=EventsExecutor,
             placeholder=placeholder)


if __name__ == '__main__':
    main()
