"""
The six-pose gait of the walk (report Fig. 6): foot targets -> joint poses.

``config/gait.yaml`` describes each pose by its foot-tip (frame 7) targets in ``base_link`` as
fractions of the step length and step height (see the comments there). This module turns them
into joint poses with a **sagittal leg IK**: yaw and both rolls zero, the foot link kept vertical
(sole level), hip pitch and knee from the two-link triangle thigh-shank to the ankle, ankle pitch
cancelling the two. Link lengths and the hip position come from the model (DH ``a`` values and
the frame-1 origin), and every pose is checked with the forward kinematics of
``hubo_kinematics`` (the design assumes the pitch axes are parallel to dh_base x at zero yaw
and roll, which the check confirms), and against the joint limits.

Pitch sign (report frame 0, x left, y backward): a positive pitch turns a link that hangs down
toward +y (backward); so a foot forward of the hip needs a negative hip pitch.
"""

from dataclasses import dataclass

from hubo_kinematics.frames import point_from_dh_base, point_to_dh_base
from hubo_kinematics.kinematics import foot_position, link_frames
import numpy as np

from .exceptions import PlanError
from .settings import load_gait

FK_CHECK_TOL = 1e-9     # [m] sagittal IK vs forward kinematics
HIP_PITCH, KNEE_PITCH, ANKLE_PITCH = 2, 3, 4  # DH indices of the three pitch joints
THIGH_ROW, SHANK_ROW, FOOT_ROW = 3, 4, 6       # DH rows whose a is the link length


@dataclass(frozen=True)
class GaitPose:
    """
    One gait pose.

    Fields: name, supporting leg, joint angles q (12,) [rad] in the model's joint order, the
    foot-tip positions [m] in base_link per leg ({'left': (3,), 'right': (3,)}) and the duration
    factor of the transition arriving at this pose.
    """

    name: str
    support: str
    q: np.ndarray
    feet: dict
    duration_scale: float

    @property
    def swing(self):
        """Return the swinging leg."""
        return 'left' if self.support == 'right' else 'right'


def _leg_geometry(leg):
    thigh, shank, foot = (abs(float(leg.a[i])) for i in (THIGH_ROW, SHANK_ROW, FOOT_ROW))
    hip = link_frames(leg, np.zeros(6))[1, :3, 3]  # frame 1 origin (hip joints) in dh_base
    return hip, thigh, shank, foot


def sagittal_leg_ik(leg, foot_dh):
    """
    Joint angles (6,) [rad] putting the foot tip of ``leg`` at ``foot_dh`` (3,) [m], dh_base.

    Only the sagittal components (y, z) relative to the hip are used; the foot's x must be the
    hip's (no roll). The foot link is kept vertical. Raises PlanError when out of reach.

    Worked example (right leg, foot 1.277 m below the hip = straight leg): all joints zero.

    >>> from hubo_kinematics.model import load_model
    >>> leg = load_model().leg('right')
    >>> bool(np.abs(sagittal_leg_ik(leg, [-0.125, 0.0, -1.277])).max() < 1e-7)
    True
    """
    hip, thigh, shank, foot = _leg_geometry(leg)
    foot_dh = np.asarray(foot_dh, dtype=float)
    if abs(foot_dh[0] - hip[0]) > FK_CHECK_TOL:
        raise PlanError(f'{leg.name} foot x = {foot_dh[0]:.4f} m (dh_base) must equal the hip '
                        f'x = {hip[0]:.4f} m in a sagittal pose')
    y, z = foot_dh[1] - hip[1], foot_dh[2] - hip[2] + foot  # ankle relative to the hip
    reach = float(np.hypot(y, z))
    if reach > thigh + shank + 1e-12 or reach < abs(thigh - shank):
        raise PlanError(f'{leg.name} foot at ({-foot_dh[1]:.3f}, {foot_dh[2]:.3f}) m (forward, '
                        f'up of base_link) is out of reach: ankle {reach:.4f} m from the hip, '
                        f'the leg reaches {thigh + shank:.4f} m')
    cos_inner = (thigh ** 2 + shank ** 2 - reach ** 2) / (2.0 * thigh * shank)
    knee = np.pi - np.arccos(np.clip(cos_inner, -1.0, 1.0))
    # Thigh angle from the downward vertical (positive = backward) = ankle direction - offset.
    hip_pitch = np.arctan2(y, -z) - np.arctan2(shank * np.sin(knee), thigh + shank * np.cos(knee))
    q = np.zeros(6)
    q[HIP_PITCH], q[KNEE_PITCH], q[ANKLE_PITCH] = hip_pitch, knee, -(hip_pitch + knee)
    return q


def gait_foot_targets(model, step_length, step_height, crouch, gait=None):
    """
    Foot-tip targets per pose: list of dicts {'left': (3,), 'right': (3,)} [m], base_link.

    The ground is the straight-leg sole height (q = 0) raised by ``crouch`` [m].
    """
    gait = gait or load_gait()
    targets = []
    for pose in gait['poses']:
        feet = {}
        for name in ('left', 'right'):
            leg = model.leg(name)
            straight = point_from_dh_base(foot_position(leg, np.zeros(6)), 'base_link', model)
            ground = straight[2] + crouch
            if name == pose['support']:
                x, z = float(pose['support_x']) * step_length, ground
            else:
                x = float(pose['swing_x']) * step_length
                z = ground + float(pose['swing_z']) * step_height
            feet[name] = np.array([x, straight[1], z])
        targets.append(feet)
    return targets


def gait_poses(model, step_length, step_height, crouch, gait=None):
    """
    Return the six :class:`GaitPose` of the walk for the given step length/height and crouch [m].

    Raises PlanError when a pose is out of reach, leaves the joint limits or has a swing foot
    that does not clear the ground.
    """
    gait = gait or load_gait()
    targets = gait_foot_targets(model, step_length, step_height, crouch, gait)
    poses = []
    for k, (pose, feet) in enumerate(zip(gait['poses'], targets)):
        label = f'walk pose {k + 1} ({pose["name"]})'
        q_legs = []
        for name in ('left', 'right'):
            leg = model.leg(name)
            target_dh = point_to_dh_base(feet[name], 'base_link', model)
            try:
                q_leg = sagittal_leg_ik(leg, target_dh)
            except PlanError as exc:
                raise PlanError(f'{label}: {exc}') from None
            error = np.linalg.norm(foot_position(leg, q_leg, model) - target_dh)
            if error > FK_CHECK_TOL:
                raise PlanError(f'{label}: sagittal IK disagrees with the forward kinematics by '
                                f'{error:.3g} m (model axes not as assumed)')
            if not leg.within_limits(q_leg):
                raise PlanError(f'{label}: {name} leg pose {np.degrees(q_leg).round(1)} deg '
                                'leaves the joint limits')
            q_legs.append(q_leg)
        swing = 'left' if pose['support'] == 'right' else 'right'
        if not feet[swing][2] > feet[pose['support']][2]:
            raise PlanError(f'{label}: the swing foot does not clear the ground')
        poses.append(GaitPose(name=pose['name'], support=pose['support'],
                              q=np.concatenate(q_legs), feet=feet,
                              duration_scale=float(pose.get('duration_scale', 1.0))))
    return poses
