"""
Frame changes between the report's frame 0 (``dh_base``) and the public ``base_link``.

``dh_base`` (report Fig. 2, frame 0): origin midway between the hip joints, x to the robot's left,
y backward, z up. ``base_link`` (REP 103): same origin, x forward, y left, z up. The fixed
transform ``T_base_link_dh_base`` is read from the model file (RotZ(+90 deg), no translation):
``p_base_link = R p_dh_base + t``.

Accepted frame names: ``''`` (means ``base_link``), ``'base_link'`` and ``'dh_base'``; any other
name raises :class:`~hubo_kinematics.exceptions.InvalidRequest`.

For example (a point 1 m to the robot's left, in dh_base, is (0, 1, 0) in base_link):

>>> point_from_dh_base([1.0, 0.0, 0.0], 'base_link').round(12).tolist()
[0.0, 1.0, 0.0]
>>> point_to_dh_base([1.0, 0.0, 0.0], '').round(12).tolist()
[0.0, -1.0, 0.0]
"""

import numpy as np

from .exceptions import InvalidRequest
from .model import FRAME_BASE_LINK, FRAME_DH_BASE, load_model

FRAMES = ('', FRAME_BASE_LINK, FRAME_DH_BASE)


def check_frame(frame):
    """
    Return the canonical name (``'base_link'`` or ``'dh_base'``) of ``frame``.

    ``''`` means ``base_link``. Raises InvalidRequest for any other name.
    """
    if frame == '' or frame == FRAME_BASE_LINK:
        return FRAME_BASE_LINK
    if frame == FRAME_DH_BASE:
        return FRAME_DH_BASE
    raise InvalidRequest(
        f'unknown frame {frame!r}: expected "" or "{FRAME_BASE_LINK}" or "{FRAME_DH_BASE}"')


def transform_frame_dh_base(frame, model=None):
    """Homogeneous transform (4, 4) T_frame_dh_base: maps dh_base coordinates to ``frame``'s."""
    if check_frame(frame) == FRAME_DH_BASE:
        return np.eye(4)
    return (model or load_model()).T_base_link_dh_base


def _rt(frame, model):
    T = transform_frame_dh_base(frame, model)
    return T[:3, :3], T[:3, 3]


def point_from_dh_base(p, frame, model=None):
    """Express points ``p`` (..., 3) [m] given in dh_base in ``frame``."""
    R, t = _rt(frame, model)
    return np.asarray(p, dtype=float) @ R.T + t


def point_to_dh_base(p, frame, model=None):
    """Express points ``p`` (..., 3) [m] given in ``frame`` in dh_base."""
    R, t = _rt(frame, model)
    return (np.asarray(p, dtype=float) - t) @ R


def vector_from_dh_base(v, frame, model=None):
    """Rotate free vectors ``v`` (..., 3) from dh_base into ``frame`` (no translation)."""
    R, _ = _rt(frame, model)
    return np.asarray(v, dtype=float) @ R.T


def vector_to_dh_base(v, frame, model=None):
    """Rotate free vectors ``v`` (..., 3) from ``frame`` into dh_base (no translation)."""
    R, _ = _rt(frame, model)
    return np.asarray(v, dtype=float) @ R


def transform_from_dh_base(T, frame, model=None):
    """Re-express poses ``T`` (..., 4, 4) T_dh_base_x as T_frame_x."""
    return transform_frame_dh_base(frame, model) @ np.asarray(T, dtype=float)


def transform_to_dh_base(T, frame, model=None):
    """Re-express poses ``T`` (..., 4, 4) T_frame_x as T_dh_base_x."""
    return np.linalg.inv(transform_frame_dh_base(frame, model)) @ np.asarray(T, dtype=float)


def jacobian_from_dh_base(J, frame, model=None):
    """Rotate position Jacobians ``J`` (..., 3, n) [m/rad] from dh_base into ``frame``."""
    R, _ = _rt(frame, model)
    return R @ np.asarray(J, dtype=float)


def quaternion_from_matrix(R):
    """
    Return the unit quaternion (x, y, z, w) of a rotation matrix ``R`` (3, 3), with w >= 0.

    Shepperd's method (numerically safe for every rotation).

    >>> quaternion_from_matrix(np.diag([1.0, -1.0, -1.0])).round(12).tolist()
    [1.0, 0.0, 0.0, 0.0]
    """
    R = np.asarray(R, dtype=float)
    trace = R[0, 0] + R[1, 1] + R[2, 2]
    k = int(np.argmax([trace, R[0, 0], R[1, 1], R[2, 2]]))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + trace)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4]
    elif k == 1:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
    elif k == 2:
        s = 2.0 * np.sqrt(1.0 - R[0, 0] + R[1, 1] - R[2, 2])
        q = [(R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 - R[0, 0] - R[1, 1] + R[2, 2])
        q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4, (R[1, 0] - R[0, 1]) / s]
    q = np.array(q)
    q /= np.linalg.norm(q)
    return -q if q[3] < 0 else q


def matrix_from_quaternion(quat):
    """Rotation matrix (3, 3) of a unit quaternion (x, y, z, w)."""
    x, y, z, w = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
