"""
The answers of the node's two services: each request's response message filled in place.

Per request there is no numpy and no parameter lookup: the scalar kinematics
(:mod:`hubo_kinematics.scalar`) and the scalar frame changes of :mod:`hubo_description.frames`
(the same numbers as the array functions), the parameter values by name (:data:`SPECS`, kept
current by the node) and the response's own messages filled in place. No rclpy:
``bench/_floor_server`` replays these answers from a server that computes nothing.
"""

import math

from hubo_common.params import DOUBLE, INTEGER, ParamSpec
from hubo_common.timing import duration_parts, NS_PER_S
from hubo_description import frames
from hubo_description.registry import FRAME_BASE_LINK, FRAME_DH_BASE
from trajectory_msgs.msg import JointTrajectoryPoint

from . import ik
from .exceptions import IKTimeout, InvalidRequest, KinematicsError, UnreachableTarget
from .kinematics import get_leg
from .scalar import scalar_leg

SPECS = (
    ParamSpec('ik_tolerance', DOUBLE, 'robust IK position tolerance [m]', 1e-12, 1e-2,
              default=ik.DEFAULT_TOL),
    ParamSpec('ik_timeout', DOUBLE, 'default robust IK time budget [s] (request timeout 0)',
              1e-3, 60.0, default=ik.DEFAULT_TIMEOUT),
    ParamSpec('ik_max_iterations', INTEGER, 'robust IK iteration budget over all restarts',
              1, 10_000_000, default=ik.DEFAULT_MAX_ITERATIONS),
    ParamSpec('paper_steps', INTEGER, "steps N of the 'paper' open-loop IK", 1, 100_000,
              default=ik.DEFAULT_PAPER_STEPS),
    ParamSpec('path_duration', DOUBLE,
              'time span [s] of the returned IK path (paper: T of its line)', 1e-3, 3600.0,
              default=ik.DEFAULT_PATH_DURATION),
    ParamSpec('rng_seed', INTEGER, 'seed of the robust IK random restarts', 0, 2 ** 31 - 1,
              default=ik.DEFAULT_RNG_SEED),
)
"""The node's parameters; each request uses a fresh generator seeded with ``rng_seed``."""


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
    values by name (:data:`SPECS`).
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
