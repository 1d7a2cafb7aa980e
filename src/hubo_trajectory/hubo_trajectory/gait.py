"""
The six-pose gait of the walk (report Fig. 6): foot targets -> joint poses.

``config/gait.yaml`` describes each pose by its foot-tip (frame 7) targets in ``base_link`` as
fractions of the step length and step height (see the comments there). This module turns them
into joint poses with the analytic **sagittal leg IK** of :mod:`hubo_kinematics.sagittal` (foot
link vertical, sole level), and checks every pose with the forward kinematics of
``hubo_kinematics`` (the sagittal IK assumes the pitch axes are parallel to dh_base x at zero yaw
and roll, which the check confirms), and against the joint limits. The crouch pose (both soles
under the hips on the walk's ground) links the stand pose to the loop.

:func:`ground_contact` checks the rule of issue 15 on sampled feet, in the fixed-base view (the
hip frame does not move, the feet move in base_link): a foot is on the ground at every sample,
none below it, and the support passes from foot to foot through double support.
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
CROUCH = 'crouch'       # name of the pose that links stand and the loop
# [m] per sample: both feet move by the same vector, i.e. in the world they stay put and the
# pelvis moves (a squat or a rise); only then may the ground move in base_link.
TOGETHER_TOL = 1e-9


@dataclass(frozen=True)
class GaitPose:
    """
    One gait pose.

    Fields: name, supporting leg (None: both feet support, the crouch), joint angles q (12,)
    [rad] in the model's joint order, the foot-tip positions [m] in base_link per leg
    ({'left': (3,), 'right': (3,)}) and the duration factor of the transition arriving at this
    pose.
    """

    name: str
    support: str
    q: np.ndarray
    feet: dict
    duration_scale: float

    @property
    def swing(self):
        """Return the swinging leg (None when both feet support)."""
        return registry.other_leg(self.support) if self.support else None


def leg_columns(model, leg_name):
    """Return the columns of leg ``leg_name``'s joints in the model's 12-joint order."""
    return [model.joint_names.index(name) for name in model.leg(leg_name).joint_names]


def straight_leg_feet(model):
    """
    Foot tips {'left': (3,), 'right': (3,)} [m] in base_link with straight legs (q = 0).

    The stand pose; its z is the stand's ground (-1.277 m: 0.46 + 0.467 + 0.35 m, Table 1).
    """
    return {name: point_from_dh_base(foot_position(model.leg(name), np.zeros(6)),
                                     registry.FRAME_BASE_LINK, model)
            for name in registry.LEGS}


def gait_foot_targets(model, step_length, step_height, crouch, gait=None):
    """
    Foot-tip targets per pose: list of dicts {'left': (3,), 'right': (3,)} [m], base_link.

    The ground is the straight-leg sole height (q = 0) raised by ``crouch`` [m].
    """
    gait = gait or load_gait()
    straight = straight_leg_feet(model)
    targets = []
    for pose in gait['poses']:
        feet = {}
        for name in registry.LEGS:
            ground = straight[name][2] + crouch
            if name == pose['support']:
                x, z = float(pose['support_x']) * step_length, ground
            else:
                x = float(pose['swing_x']) * step_length
                z = ground + float(pose['swing_z']) * step_height
            feet[name] = np.array([x, straight[name][1], z])
        targets.append(feet)
    return targets


def pose_joints(model, label, feet):
    """
    Joints (12,) [rad] putting the feet at ``feet`` ({leg: (3,)} [m], base_link), sole level.

    The sagittal IK per leg, checked against the forward kinematics and the joint limits;
    raises PlanError naming ``label`` otherwise.
    """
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
    return np.concatenate(q_legs)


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
        q = pose_joints(model, label, feet)
        swing, swing_z = registry.other_leg(pose['support']), float(pose['swing_z'])
        if swing_z < 0.0 or (swing_z > 0.0 and not feet[swing][2] > feet[pose['support']][2]):
            raise PlanError(f'{label}: the swing foot does not clear the ground')
        poses.append(GaitPose(name=pose['name'], support=pose['support'], q=q, feet=feet,
                              duration_scale=float(pose.get('duration_scale', 1.0))))
    return poses


def crouch_pose(model, crouch):
    """
    Return the crouch :class:`GaitPose`: both soles under the hips on the walk's ground.

    Each foot tip at its hip's lateral offset, x = 0, z = the straight-leg sole height + ``crouch``
    [m] (the walk's ground), sole level (sagittal IK); both feet support (``support`` None). Both
    legs get the same joints (the legs are mirror images), e.g. hip pitch -20.9, knee 41.5,
    ankle pitch -20.6 deg for crouch 0.06 m (the sums cancel: the sole stays level).
    """
    straight = straight_leg_feet(model)
    feet = {name: straight[name] + np.array([0.0, 0.0, crouch]) for name in registry.LEGS}
    return GaitPose(name=CROUCH, support=None, q=pose_joints(model, CROUCH, feet), feet=feet,
                    duration_scale=1.0)


def entry_exit_poses(gait=None):
    """
    Pose numbers (1-based) of the walk's entry and exit: ([entry_from, ..., 6], [2, ..., exit_to]).

    The entry goes crouch -> entry_from -> ... -> 6 -> (pose 1, the loop's start), the exit
    (pose 1, the loop's end) -> 2 -> ... -> exit_to -> crouch, both on the loop's own transitions
    (gait.yaml ``entry_from``, ``exit_to``); pose 1 itself is neither.

    >>> entry_exit_poses({'poses': [{}] * 6, 'entry_from': 5, 'exit_to': 2})
    ([5, 6], [2])
    """
    gait = gait or load_gait()
    count = len(gait['poses'])
    first, last = int(gait['entry_from']), int(gait['exit_to'])
    for key, value in (('entry_from', first), ('exit_to', last)):
        if not 1 <= value <= count:
            raise PlanError(f'gait {key} = {value} is not a pose number 1-{count}')
    return list(range(first, count + 1)) if first > 1 else [], list(range(2, last + 1))


def exit_transition_count(gait=None):
    """
    Pose transitions (zero-velocity spans) of the exit of a walk that does not loop.

    Pose 1 -> ... -> exit_to, then -> crouch, then the rise to stand: 3 for the default gait.
    """
    return len(entry_exit_poses(gait)[1]) + 2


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


def feet_positions(model, q):
    """Foot tips {'left': (n, 3), 'right': (n, 3)} [m] in base_link of joints ``q`` (n, 12)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    return {name: point_from_dh_base(foot_position(model.leg(name), q[:, leg_columns(model, name)],
                                                   model), registry.FRAME_BASE_LINK, model)
            for name in registry.LEGS}


@dataclass(frozen=True)
class GroundContact:
    """
    Ground contact of sampled feet, fixed-base view: see :func:`ground_contact`.

    Fields: sample times t (n,) [s], the ground height (n,) [m] (base_link z), each sole's height
    above it (n, 2) [m] (columns in ``registry.LEGS`` order) and the contact tolerance [m].
    """

    t: np.ndarray
    ground: np.ndarray
    height: np.ndarray
    tolerance: float

    @property
    def contact(self):
        """Return (n, 2) bool: the sole is within ``tolerance`` of the ground."""
        return np.abs(self.height) <= self.tolerance

    def problems(self):
        """
        Return the broken rules (list of str, empty when all hold), each at its first sample.

        Rules: (1) at least one foot on the ground at every sample; (2) no sole below the ground
        by more than the tolerance; (3) the support passes from one foot to the other only
        through double support (no sample with only the left foot on the ground directly
        followed by one with only the right, or the reverse).
        """
        found = []
        contact, mm = self.contact, 1e3
        airborne = np.flatnonzero(~contact.any(axis=1))
        if airborne.size:
            k = airborne[0]
            nearest = self.height[k, np.argmin(np.abs(self.height[k]))]
            found.append(f'no foot on the ground at t = {self.t[k]:.3f} s (the nearest sole '
                         f'{nearest * mm:+.2f} mm from it; {airborne.size} such samples)')
        below = np.argwhere(self.height < -self.tolerance)
        if below.size:
            k, leg = below[0]
            found.append(f'{registry.LEGS[leg]} sole {-self.height[k, leg] * mm:.2f} mm below '
                         f'the ground at t = {self.t[k]:.3f} s')
        single = np.flatnonzero(contact.sum(axis=1) == 1)
        leg = contact[single].argmax(axis=1)
        jump = (np.diff(single) == 1) & (np.diff(leg) != 0)
        if np.any(jump):
            k = single[1:][jump][0]
            found.append(f'the support passes from the {registry.LEGS[leg[:-1][jump][0]]} foot '
                         f'to the other at t = {self.t[k]:.3f} s without double support')
        return found


def ground_contact(t, feet, tolerance, together_tol=TOGETHER_TOL):
    """
    Track the ground under sampled feet and measure each sole's height above it.

    ``t`` (n,) [s], ``feet`` {'left': (n, 3), 'right': (n, 3)} [m] in base_link (fixed-base view:
    the hip frame does not move; in the world the support foot stays where it is), ``tolerance``
    [m] (the model's ``sole.contact_tolerance``). The ground at the first sample is the lower
    sole's height (the robot starts standing on it). It stays at that height, except while both
    soles are on it and move by the same vector from one sample to the next (within
    ``together_tol`` [m]): then, in the world, both feet stay put and the pelvis moves (a squat
    or a rise), and the ground moves with the soles. So a joint-space blend that lifts both
    feet, not together, is seen as it is: no foot on the ground.

    >>> up = np.linspace(0.0, 0.06, 4)[:, None] * [0.0, 0.0, 1.0]
    >>> feet = {'left': up - [0, 0, 1.277], 'right': up - [0, 0, 1.277]}
    >>> squat = ground_contact(np.arange(4) * 1e-3, feet, 5e-4)
    >>> squat.ground.round(3).tolist(), squat.problems()
    ([-1.277, -1.257, -1.237, -1.217], [])
    >>> feet['left'] = feet['left'] + up / 2.0                    # the left foot rises more
    >>> ground_contact(np.arange(4) * 1e-3, feet, 5e-4).problems()[0]
    'no foot on the ground at t = 0.001 s (the nearest sole +20.00 mm from it; 3 such samples)'
    """
    t = np.asarray(t, dtype=float)
    z = np.column_stack([feet[name][:, 2] for name in registry.LEGS])
    left, right = (np.asarray(feet[name], dtype=float) for name in registry.LEGS)
    # together[k]: from sample k - 1 to k both feet moved by the same vector.
    together = np.concatenate(([False], np.all(np.abs(np.diff(left - right, axis=0))
                                               <= together_tol, axis=1)))
    lift = np.zeros(t.size)                     # ground change at each sample
    ground = float(z[0].min())
    edges = np.flatnonzero(np.diff(together.astype(int)))
    starts, ends = edges[::2] + 1, edges[1::2] + 1     # runs [start, end) of together samples
    if together[-1]:
        ends = np.append(ends, t.size)
    for a, b in zip(starts, ends):
        if np.all(np.abs(z[a - 1] - ground) <= tolerance):  # both on the ground: they carry it
            lift[a:b] = np.diff(z[a - 1:b, 0])
            ground += lift[a:b].sum()
    track = float(z[0].min()) + np.cumsum(lift)
    return GroundContact(t=t, ground=track, height=z - track[:, None], tolerance=float(tolerance))
