"""
The six-pose gait of the walk (report Fig. 6): foot targets -> joint poses.

``config/gait.yaml`` describes each pose by its foot-tip (frame 7) targets in ``base_link`` as
fractions of the step length and step height (see the comments there). This module turns them
into joint poses with the analytic **sagittal leg IK** of :mod:`hubo_kinematics.sagittal` (foot
link vertical, sole level), and checks every pose with the forward kinematics of
``hubo_kinematics`` (the sagittal IK assumes the pitch axes are parallel to dh_base x at zero yaw
and roll, which the check confirms), and against the joint limits.
"""

from dataclasses import dataclass

from hubo_description import registry
from hubo_description.frames import point_from_dh_base, point_to_dh_base
from hubo_kinematics.exceptions import KinematicsError
from hubo_kinematics.kinematics import foot_position
from hubo_kinematics.sagittal import sagittal_leg_ik
import numpy as np

from .exceptions import PlanError
from .settings import load_gait

FK_CHECK_TOL = 1e-9     # [m] sagittal IK vs forward kinematics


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
        return registry.other_leg(self.support)


def leg_columns(model, leg_name):
    """Return the columns of leg ``leg_name``'s joints in the model's 12-joint order."""
    return [model.joint_names.index(name) for name in model.leg(leg_name).joint_names]


def gait_foot_targets(model, step_length, step_height, crouch, gait=None):
    """
    Foot-tip targets per pose: list of dicts {'left': (3,), 'right': (3,)} [m], base_link.

    The ground is the straight-leg sole height (q = 0) raised by ``crouch`` [m].
    """
    gait = gait or load_gait()
    targets = []
    for pose in gait['poses']:
        feet = {}
        for name in registry.LEGS:
            leg = model.leg(name)
            straight = point_from_dh_base(foot_position(leg, np.zeros(6)),
                                          registry.FRAME_BASE_LINK, model)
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
        for name in registry.LEGS:
            leg = model.leg(name)
            target_dh = point_to_dh_base(feet[name], registry.FRAME_BASE_LINK, model)
            try:
                q_leg = sagittal_leg_ik(leg, target_dh)
            except KinematicsError as exc:
                raise PlanError(f'{label}: {exc}') from None
            error = np.linalg.norm(foot_position(leg, q_leg, model) - target_dh)
            if error > FK_CHECK_TOL:
                raise PlanError(f'{label}: sagittal IK disagrees with the forward kinematics by '
                                f'{error:.3g} m (model axes not as assumed)')
            if not leg.within_limits(q_leg):
                raise PlanError(f'{label}: {name} leg pose {np.degrees(q_leg).round(1)} deg '
                                'leaves the joint limits')
            q_legs.append(q_leg)
        swing, swing_z = registry.other_leg(pose['support']), float(pose['swing_z'])
        if swing_z < 0.0 or (swing_z > 0.0 and not feet[swing][2] > feet[pose['support']][2]):
            raise PlanError(f'{label}: the swing foot does not clear the ground')
        poses.append(GaitPose(name=pose['name'], support=pose['support'],
                              q=np.concatenate(q_legs), feet=feet,
                              duration_scale=float(pose.get('duration_scale', 1.0))))
    return poses


def transition_leg_samples(model, pose, nxt, progress):
    """
    Return the joints (m, 12) [rad] of the transition ``pose`` -> ``nxt`` at ``progress`` (m,).

    ``progress`` in [0, 1]. Each foot moves on the straight line between its two targets [m,
    base_link] at that progress, and the sagittal IK gives the joints: a foot on the ground at
    both ends stays on it exactly (a joint-space cubic between the poses let the support foot
    dip up to 3.4 mm below the ground).
    """
    progress = np.asarray(progress, dtype=float)
    q = np.empty((progress.size, len(model.joint_names)))
    for name in registry.LEGS:
        leg, cols = model.leg(name), leg_columns(model, name)
        p0, p1 = pose.feet[name], nxt.feet[name]
        targets = point_to_dh_base(p0 + progress[:, None] * (p1 - p0),
                                   registry.FRAME_BASE_LINK, model)
        try:
            q[:, cols] = sagittal_leg_ik(leg, targets)
        except KinematicsError as exc:
            raise PlanError(f'walk {pose.name} -> {nxt.name}: {exc}') from None
    return q
