"""
Forward kinematics and position Jacobian of one HUBO FX-1 leg (report section B, Fig. 2).

Craig's modified DH convention, rows read from the model file:
``T_{i-1,i} = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i)`` with
``theta_i = theta_offset_i + q_i`` for the six joints and frame 7 (the foot tip) fixed
(theta_7 = theta_offset_7). All results are in frame 0 = ``dh_base`` (x left, y backward, z up);
use :mod:`hubo_description.frames` for ``base_link``.

Every function takes ``leg`` as ``'left'``/``'right'`` or a
:class:`~hubo_description.model.LegModel` and ``q`` [rad] of shape (..., 6) in DH order
(hip_yaw, hip_roll, hip_pitch, knee_pitch, ankle_pitch, ankle_roll), and is vectorised over the
leading dimensions.

For example, at q = 0 the left foot tip is 0.125 m left of the origin and 1.277 m below it:

>>> forward_kinematics('left', [0, 0, 0, 0, 0, 0])[:3, 3].round(12).tolist()
[0.125, 0.0, -1.277]
"""

from hubo_description.model import LegModel, load_model
import numpy as np

from .exceptions import InvalidRequest

N_JOINTS = 6
N_FRAMES = 8  # frames 0..7 (0 = dh_base, 7 = foot tip)


def get_leg(leg, model=None):
    """Resolve ``leg`` (name or LegModel) to a LegModel; InvalidRequest for unknown names."""
    if isinstance(leg, LegModel):
        return leg
    model = model or load_model()
    if not isinstance(leg, str) or leg not in model.legs:
        raise InvalidRequest(f'unknown leg {leg!r}: expected "left" or "right"')
    return model.legs[leg]


def as_joint_array(q, name='q'):
    """Return ``q`` as a float array (..., 6); InvalidRequest on a wrong last axis or NaN/inf."""
    try:
        q = np.asarray(q, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidRequest(f'{name} is not numeric: {exc}') from None
    if q.ndim == 0 or q.shape[-1] != N_JOINTS:
        raise InvalidRequest(
            f'{name} must have {N_JOINTS} joint values (DH order), got shape {q.shape}')
    if not np.all(np.isfinite(q)):
        raise InvalidRequest(f'{name} contains NaN or inf')
    return q


def dh_transform(alpha, a, theta, d):
    """
    Modified-DH link transform RotX(alpha) TransX(a) RotZ(theta) TransZ(d), shape (..., 4, 4).

    Angles [rad], lengths [m]; arguments broadcast against each other.

    >>> dh_transform(0.0, 0.5, np.pi / 2, 0.0)[:3, :].round(12).tolist()
    [[0.0, -1.0, 0.0, 0.5], [1.0, 0.0, -0.0, -0.0], [0.0, 0.0, 1.0, 0.0]]
    """
    alpha, a, theta, d = np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                               for x in (alpha, a, theta, d)))
    ca, sa = np.cos(alpha), np.sin(alpha)
    # Exact 0/+-1 for multiples of 90 deg (the table's alphas), so zero-q frames are exact.
    ca = np.where(np.abs(ca) < 1e-15, 0.0, ca)
    sa = np.where(np.abs(sa) < 1e-15, 0.0, sa)
    ct, st = np.cos(theta), np.sin(theta)
    T = np.zeros(alpha.shape + (4, 4))
    T[..., 0, 0] = ct
    T[..., 0, 1] = -st
    T[..., 0, 3] = a
    T[..., 1, 0] = st * ca
    T[..., 1, 1] = ct * ca
    T[..., 1, 2] = -sa
    T[..., 1, 3] = -sa * d
    T[..., 2, 0] = st * sa
    T[..., 2, 1] = ct * sa
    T[..., 2, 2] = ca
    T[..., 2, 3] = ca * d
    T[..., 3, 3] = 1.0
    return T


def link_frames(leg, q, model=None):
    """
    Poses (..., 8, 4, 4) of frames 0..7 in dh_base (frame 0 = identity, 7 = foot tip).

    >>> link_frames('right', np.zeros(6))[3, :3, 3].round(12).tolist()  # hip joint centre
    [-0.125, 0.0, 0.0]
    """
    leg = get_leg(leg, model)
    q = as_joint_array(q)
    lead = q.shape[:-1]
    theta = np.concatenate([q, np.zeros(lead + (1,))], axis=-1) + leg.theta_offset
    local = dh_transform(leg.alpha, leg.a, theta, leg.d)  # (..., 7, 4, 4)
    frames = np.empty(lead + (N_FRAMES, 4, 4))
    frames[..., 0, :, :] = np.eye(4)
    T = local[..., 0, :, :]
    frames[..., 1, :, :] = T
    for i in range(1, N_FRAMES - 1):
        T = T @ local[..., i, :, :]
        frames[..., i + 1, :, :] = T
    return frames


def forward_kinematics(leg, q, model=None):
    """
    Foot-tip pose T_dh_base_foot (..., 4, 4) (frame 7) for joint angles ``q`` (..., 6) [rad].

    >>> forward_kinematics('right', [0, 0, 0, 0, 0, 0])[:3, 3].round(12).tolist()
    [-0.125, 0.0, -1.277]
    """
    return link_frames(leg, q, model)[..., N_FRAMES - 1, :, :]


def foot_position(leg, q, model=None):
    """Foot-tip position (..., 3) [m] in dh_base."""
    return link_frames(leg, q, model)[..., N_FRAMES - 1, :3, 3]


def jacobian_from_frames(frames):
    """
    Position Jacobian (..., 3, 6) [m/rad] of the foot from frames (..., 8, 4, 4).

    Column i is ``z_i x (p_7 - p_i)`` (revolute joint i = 1..6, all quantities in dh_base).
    """
    z = frames[..., 1:N_JOINTS + 1, :3, 2]
    p = frames[..., 1:N_JOINTS + 1, :3, 3]
    p_foot = frames[..., N_FRAMES - 1, None, :3, 3]
    return np.swapaxes(np.cross(z, p_foot - p), -1, -2)


def position_jacobian(leg, q, model=None):
    """
    Position Jacobian d p_foot / d q (..., 3, 6) [m/rad], in dh_base.

    At q = 0 the foot hangs 1.277 m below the hip: hip yaw does not move it, hip roll (axis -y)
    swings it along +x at 1.277 m/rad:

    >>> (position_jacobian('right', np.zeros(6))[:, :2].round(12) + 0.0).tolist()
    [[0.0, 1.277], [0.0, 0.0], [0.0, 0.0]]
    """
    return jacobian_from_frames(link_frames(leg, q, model))


def joint_axes(leg, q, model=None):
    """Return the unit joint axes z_1..z_6 (..., 6, 3) in dh_base."""
    return link_frames(leg, q, model)[..., 1:N_JOINTS + 1, :3, 2]
