"""
An analytic sagittal leg IK: the foot tip in the hip's sagittal plane, sole level (walk gait).

Yaw and both rolls zero, the foot link kept vertical, hip pitch and knee from the two-link
triangle thigh-shank to the ankle, ankle pitch cancelling the two. Link lengths and the hip
position come from the model (DH ``a`` values and the frame-1 origin). The general IK is
:mod:`hubo_kinematics.ik`; this closed form is what the gait of Fig. 6 needs.

Pitch sign (report frame 0, x left, y backward): a positive pitch turns a link that hangs down
toward +y (backward); so a foot forward of the hip needs a negative hip pitch.
"""

import numpy as np

from .exceptions import InvalidRequest, UnreachableTarget
from .kinematics import link_frames

SAGITTAL_TOL = 1e-9     # [m] how far the foot may be beside the hip's sagittal plane
HIP_PITCH, KNEE_PITCH, ANKLE_PITCH = 2, 3, 4  # DH indices of the three pitch joints
THIGH_ROW, SHANK_ROW, FOOT_ROW = 3, 4, 6       # DH rows whose a is the link length


def _leg_geometry(leg):
    thigh, shank, foot = (abs(float(leg.a[i])) for i in (THIGH_ROW, SHANK_ROW, FOOT_ROW))
    hip = link_frames(leg, np.zeros(6))[1, :3, 3]  # frame 1 origin (hip joints) in dh_base
    return hip, thigh, shank, foot


def sagittal_leg_ik(leg, foot_dh):
    """
    Return the joints (..., 6) [rad] putting ``leg``'s foot tip at ``foot_dh`` (..., 3) [m].

    ``foot_dh`` is in dh_base; only its sagittal components (y, z) relative to the hip are
    used, and its x must be the hip's (no roll). The foot link is kept vertical. Vectorised
    over leading dimensions (one geometry for all). Raises InvalidRequest for a foot beside the
    hip's sagittal plane, UnreachableTarget when out of reach (naming the first such target).

    Worked example (right leg, foot 1.277 m below the hip = straight leg): all joints zero.

    >>> from hubo_description.model import load_model
    >>> leg = load_model().leg('right')
    >>> bool(np.abs(sagittal_leg_ik(leg, [-0.125, 0.0, -1.277])).max() < 1e-7)
    True
    """
    hip, thigh, shank, foot = _leg_geometry(leg)
    foot_dh = np.asarray(foot_dh, dtype=float)
    beside = np.abs(foot_dh[..., 0] - hip[0]) > SAGITTAL_TOL
    if np.any(beside):
        bad = foot_dh[beside][0]
        raise InvalidRequest(f'{leg.name} foot x = {bad[0]:.4f} m (dh_base) must equal the '
                             f'hip x = {hip[0]:.4f} m in a sagittal pose')
    y, z = foot_dh[..., 1] - hip[1], foot_dh[..., 2] - hip[2] + foot  # ankle from the hip
    reach = np.hypot(y, z)
    out = (reach > thigh + shank + 1e-12) | (reach < abs(thigh - shank))
    if np.any(out):
        bad, far = foot_dh[out][0], float(reach[out][0])
        raise UnreachableTarget(f'{leg.name} foot at ({-bad[1]:.3f}, {bad[2]:.3f}) m '
                                f'(forward, up of base_link) is out of reach: ankle '
                                f'{far:.4f} m from the hip, the leg reaches '
                                f'{thigh + shank:.4f} m')
    cos_inner = (thigh ** 2 + shank ** 2 - reach ** 2) / (2.0 * thigh * shank)
    knee = np.pi - np.arccos(np.clip(cos_inner, -1.0, 1.0))
    # Thigh angle from the downward vertical (positive = backward) = ankle direction - offset.
    hip_pitch = np.arctan2(y, -z) - np.arctan2(shank * np.sin(knee), thigh + shank * np.cos(knee))
    q = np.zeros(foot_dh.shape[:-1] + (6,))
    q[..., HIP_PITCH], q[..., KNEE_PITCH] = hip_pitch, knee
    q[..., ANKLE_PITCH] = -(hip_pitch + knee)
    return q
