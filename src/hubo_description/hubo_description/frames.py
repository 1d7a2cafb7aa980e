"""
Frame changes between the report's frame 0 (``dh_base``) and the public ``base_link``.

``dh_base`` (report Fig. 2, frame 0): origin midway between the hip joints, x to the robot's left,
y backward, z up. ``base_link`` (REP 103): same origin, x forward, y left, z up. The fixed
transform ``T_base_link_dh_base`` is read from the model file (RotZ(+90 deg), no translation):
``p_base_link = R p_dh_base + t``.

Accepted frame names: ``''`` (means ``base_link``), ``'base_link'`` and ``'dh_base'``; any other
name raises :class:`~hubo_description.errors.InvalidRequest`.

For example (a point 1 m to the robot's left, in dh_base, is (0, 1, 0) in base_link):

>>> point_from_dh_base([1.0, 0.0, 0.0], 'base_link').round(12).tolist()
[0.0, 1.0, 0.0]
>>> point_to_dh_base([1.0, 0.0, 0.0], '').round(12).tolist()
[0.0, -1.0, 0.0]
"""

import math

import numpy as np

from .errors import InvalidRequest
from .model import load_model
from .registry import FRAME_BASE_LINK, FRAME_DH_BASE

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

    Shepperd's method (numerically safe for every rotation); :func:`quaternion_xyzw` as an array.

    >>> quaternion_from_matrix(np.diag([1.0, -1.0, -1.0])).round(12).tolist()
    [1.0, 0.0, 0.0, 0.0]
    """
    return np.array(quaternion_xyzw(np.asarray(R, dtype=float).tolist()))


def quaternion_xyzw(R):
    """
    Return the unit quaternion (x, y, z, w) of rotation ``R`` (3 rows of 3 floats), w >= 0.

    Scalar Shepperd's method (no numpy: a few microseconds for one rotation).

    >>> quaternion_xyzw([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    (1.0, 0.0, 0.0, 0.0)
    """
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    trace = r00 + r11 + r22
    diagonal = (trace, r00, r11, r22)
    k = max(range(4), key=diagonal.__getitem__)   # the first largest, as numpy's argmax
    if k == 0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = ((r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s, s / 4)
    elif k == 1:
        s = 2.0 * math.sqrt(1.0 + r00 - r11 - r22)
        q = (s / 4, (r01 + r10) / s, (r02 + r20) / s, (r21 - r12) / s)
    elif k == 2:
        s = 2.0 * math.sqrt(1.0 - r00 + r11 - r22)
        q = ((r01 + r10) / s, s / 4, (r12 + r21) / s, (r02 - r20) / s)
    else:
        s = 2.0 * math.sqrt(1.0 - r00 - r11 + r22)
        q = ((r02 + r20) / s, (r12 + r21) / s, s / 4, (r10 - r01) / s)
    x, y, z, w = q
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return (-x, -y, -z, -w) if w < 0 else (x, y, z, w)


def rotation_translation(frame, model=None):
    """
    ``(R, t)`` of T_frame_dh_base as floats: R 3 rows of 3, t 3 values (for scalar code paths).

    With :func:`rotate`, :func:`transform_point` and :func:`transform_point_back` it gives the
    same numbers as the array functions above for one point, vector or pose.
    """
    T = transform_frame_dh_base(frame, model)
    return (tuple(tuple(float(v) for v in row[:3]) for row in T[:3]),
            tuple(float(v) for v in T[:3, 3]))


def rotate(R, v):
    """``R v`` for R 3 rows of 3 floats and a 3-vector ``v`` (a tuple)."""
    x, y, z = v
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    return (r00 * x + r01 * y + r02 * z, r10 * x + r11 * y + r12 * z, r20 * x + r21 * y + r22 * z)


def transform_point(R, t, p):
    """``R p + t``: point ``p`` (3 floats) in dh_base expressed in the frame of ``(R, t)``."""
    x, y, z = p
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    return (r00 * x + r01 * y + r02 * z + t[0], r10 * x + r11 * y + r12 * z + t[1],
            r20 * x + r21 * y + r22 * z + t[2])


def transform_point_back(R, t, p):
    """``R^T (p - t)``: point ``p`` (3 floats) of the frame of ``(R, t)`` in dh_base."""
    x, y, z = p[0] - t[0], p[1] - t[1], p[2] - t[2]
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    return (x * r00 + y * r10 + z * r20, x * r01 + y * r11 + z * r21, x * r02 + y * r12 + z * r22)


def matrix_from_quaternion(quat):
    """Rotation matrix (3, 3) of a unit quaternion (x, y, z, w)."""
    x, y, z, w = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
