"""
An analytic leg IK with the sole level and the foot not yawed: the foot tip anywhere in reach.

The sagittal IK (:mod:`hubo_kinematics.sagittal`) keeps both rolls zero, so a foot can only move
in its hip's sagittal plane. A balanced walk shifts the pelvis sideways over the support foot,
so the foot is also beside the hip: here the hip roll ``phi`` tilts the leg plane about the roll
axis through the hip, hip pitch and knee solve the two-link triangle thigh-shank to the ankle in
that tilted plane, the ankle pitch cancels the two (as in the sagittal IK) and the ankle roll
cancels ``phi``: the foot link hangs vertically and the foot frame has its zero-pose rotation
(sole level, no yaw). Hip yaw stays 0.

Geometry and signs come from the DH model at q = 0, not from assumptions: the hip is frame 1's
origin (where the roll and pitch axes cross), the roll axis ``u`` is z_2 and a positive roll
swings a hanging link toward ``w = u x down``; a positive pitch (axis z_3) swings it toward
``b = z_3 x down``, which must lie along the roll axis (pitch axes perpendicular to the roll
axis); the ankle roll axis z_6 is parallel (ankle roll = -phi) or antiparallel (+phi) to z_2.
For the HUBO FX-1 (both legs): u = -y and z_6 = -y of dh_base, so a positive hip roll moves the
foot to the robot's left (dh_base +x) and the ankle roll is -phi; b = +y (backward).

With the ankle A = foot tip + foot length up (the foot link vertical) and d = A - hip:
``phi = atan2(d . w, d . down)``; in the tilted plane the ankle is ``r = hypot(d . w, d . down)``
below the hip and ``d . b`` behind it, and the sagittal formulas apply to (d . b, -r).
"""

from hubo_description.frames import point_to_dh_base
from hubo_description.registry import FRAME_BASE_LINK
import numpy as np

from .exceptions import InvalidRequest, UnreachableTarget
from .kinematics import get_leg, link_frames
from .sagittal import _leg_geometry, ANKLE_PITCH, HIP_PITCH, KNEE_PITCH

HIP_ROLL, ANKLE_ROLL = 1, 5            # DH indices of the two roll joints
DOWN = np.array([0.0, 0.0, -1.0])      # dh_base: gravity's direction
AXIS_TOL = 1e-12                       # how parallel the model's axes must be


def _roll_geometry(leg):
    """Roll axis u, roll direction w, backward direction b, ankle roll sign, all from FK."""
    frames = link_frames(leg, np.zeros(6))
    axes = frames[1:7, :3, 2]                          # z_1 .. z_6 in dh_base at q = 0
    u = axes[HIP_ROLL]
    w = np.cross(u, DOWN)
    b = np.cross(axes[HIP_PITCH], DOWN)
    pitch_parallel = all(abs(abs(float(axes[i] @ axes[HIP_PITCH])) - 1.0) < AXIS_TOL
                         for i in (KNEE_PITCH, ANKLE_PITCH))
    ankle_roll_along_u = float(axes[ANKLE_ROLL] @ u)
    if (abs(float(axes[0] @ DOWN)) < 1.0 - AXIS_TOL or abs(abs(float(b @ u)) - 1.0) > AXIS_TOL
            or not pitch_parallel or abs(abs(ankle_roll_along_u) - 1.0) > AXIS_TOL):
        raise InvalidRequest(f'{leg.name} leg: the model axes at q = 0 are not vertical yaw, '
                             'horizontal roll, parallel pitch axes: level-foot IK not applicable')
    return u, w, b, -np.sign(ankle_roll_along_u)


def level_foot_ik(leg, foot, frame=FRAME_BASE_LINK, model=None):
    """
    Return the joints (..., 6) [rad] putting the foot tip of ``leg`` at ``foot`` (..., 3) [m].

    ``foot`` is in ``frame`` (base_link by default, or dh_base). The sole stays level and the
    foot is not yawed: the foot frame has its zero-pose rotation; hip yaw is 0. Vectorised over
    leading dimensions. ``leg`` is ``'left'``/``'right'`` or a LegModel. Raises InvalidRequest
    for a malformed target, UnreachableTarget when out of reach (naming the first such target).
    Joint limits are not checked (the planner does, on the whole motion).

    Worked example (left foot 0.1 m left of its hip and 1.2 m below base_link): hip roll
    atan2(0.1, 0.85) = 0.1171 rad (the ankle 0.35 m above the tip), ankle roll the opposite.

    >>> q = level_foot_ik('left', [0.0, 0.225, -1.2])
    >>> np.round(q[[1, 5]], 4).tolist()
    [0.1171, -0.1171]
    """
    leg = get_leg(leg, model)
    try:
        foot = np.asarray(foot, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidRequest(f'foot target is not numeric: {exc}') from None
    if foot.ndim == 0 or foot.shape[-1] != 3 or not np.all(np.isfinite(foot)):
        raise InvalidRequest(f'foot target must be finite points (..., 3), got shape {foot.shape}')
    foot_dh = point_to_dh_base(foot, frame, model)
    hip, thigh, shank, foot_length = _leg_geometry(leg)
    u, w, b, ankle_roll_sign = _roll_geometry(leg)
    d = foot_dh - DOWN * foot_length - hip            # ankle (above the foot tip) from the hip
    lateral, down, back = d @ w, d @ DOWN, d @ b
    phi = np.arctan2(lateral, down)
    below = np.hypot(lateral, down)                    # ankle below the hip in the tilted plane
    reach = np.hypot(back, below)
    out = (reach > thigh + shank + 1e-12) | (reach < abs(thigh - shank))
    if np.any(out):
        bad, far = foot[out][0], float(reach[out][0])
        raise UnreachableTarget(f'{leg.name} foot at {np.round(bad, 4).tolist()} m ({frame}) is '
                                f'out of reach with a level sole: ankle {far:.4f} m from the '
                                f'hip, the leg reaches {thigh + shank:.4f} m')
    cos_inner = (thigh ** 2 + shank ** 2 - reach ** 2) / (2.0 * thigh * shank)
    knee = np.pi - np.arccos(np.clip(cos_inner, -1.0, 1.0))
    # Thigh angle from the tilted plane's downward axis (positive = backward), as sagittal.py.
    hip_pitch = np.arctan2(back, below) - np.arctan2(shank * np.sin(knee),
                                                     thigh + shank * np.cos(knee))
    q = np.zeros(foot_dh.shape[:-1] + (6,))
    q[..., HIP_ROLL], q[..., ANKLE_ROLL] = phi, ankle_roll_sign * phi
    q[..., HIP_PITCH], q[..., KNEE_PITCH] = hip_pitch, knee
    q[..., ANKLE_PITCH] = -(hip_pitch + knee)
    return q
