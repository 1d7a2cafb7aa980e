"""
Pinocchio models of one leg (from the raw YAML) and of the whole robot: the tests' reference.

A code path separate from :mod:`hubo_dynamics.rnea` and ``hubo_description.model``: it reads the
raw YAML itself, places revolute-Z joints with pinocchio ``SE3`` products of the raw DH numbers
and builds the link inertias with ``pin.Inertia.FromCylinder`` (cylinder along z) rotated onto the
link axis. Only the tests, ``bench/dynamics`` and ``bench/balance`` import it (pinocchio is a
test dependency).

:func:`build_robot_model` and :func:`free_flyer_reference`: the whole robot on pinocchio's
free-flyer joint (from the generated URDF), the reference of :mod:`hubo_dynamics.balance`.
"""

from dataclasses import dataclass

from hubo_description.model import default_model_path, load_model
from hubo_description.urdf import robot_urdf
import numpy as np
import pinocchio as pin
import yaml

# Rotation taking the cylinder's z axis onto the link frame's axis named in the YAML.
_AXIS_ROTATION = {'x': pin.utils.rotate('y', np.pi / 2), 'y': pin.utils.rotate('x', -np.pi / 2),
                  'z': np.eye(3)}


def build_leg_model(leg_name, model_file=None, link_mass=None, gravity=None):
    """
    ``pin.Model`` of leg ``'left'`` or ``'right'`` (6 revolute-Z joints, DH order, frame 0 root).

    ``link_mass`` (6,) [kg] overrides the YAML masses; ``gravity`` [m/s^2] overrides the YAML's
    value (pinocchio gravity = (0, 0, -g) in frame 0). The foot tip row (massless, fixed) is not
    needed by rnea and is left out.
    """
    with open(model_file or default_model_path(), encoding='utf-8') as stream:
        raw = yaml.safe_load(stream)
    sign = float(raw['legs'][leg_name]['lateral_sign'])
    prefix = raw['legs'][leg_name]['prefix']
    model = pin.Model()
    parent = 0
    for k, (row, link) in enumerate(zip(raw['dh'][:6], raw['links'])):
        a = float(row['a']) * (sign if row.get('lateral') else 1.0)
        placement = (pin.SE3(pin.utils.rotate('x', np.deg2rad(float(row['alpha_deg']))),
                             np.zeros(3))
                     * pin.SE3(np.eye(3), np.array([a, 0.0, 0.0]))
                     * pin.SE3(pin.utils.rotate('z', np.deg2rad(float(row['theta_offset_deg']))),
                               np.zeros(3))
                     * pin.SE3(np.eye(3), np.array([0.0, 0.0, float(row['d'])])))
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, prefix + row['joint'])
        mass = float(link['mass']) if link_mass is None else float(link_mass[k])
        cylinder = pin.Inertia.FromCylinder(mass, float(link['radius']), float(link['length']))
        com_frame = pin.SE3(_AXIS_ROTATION[link['axis']], np.array(link['com'], dtype=float))
        model.appendBodyToJoint(parent, com_frame.act(cylinder), pin.SE3.Identity())
    g = float(raw['gravity']) if gravity is None else float(gravity)
    model.gravity = pin.Motion(np.array([0.0, 0.0, -g]), np.zeros(3))
    return model


def rnea_loop(model, Q, QD, QDD):
    """Pinocchio ``rnea`` called once per sample in a Python loop: torques (N, 6) [N m]."""
    data = model.createData()
    return np.array([pin.rnea(model, data, q, qd, qdd).copy() for q, qd, qdd in zip(Q, QD, QDD)])


def build_robot_model(model_file=None):
    """
    Free-flyer ``pin.Model`` of the whole robot: the generated URDF on a free-flyer root joint.

    ``hubo_description.urdf.robot_urdf`` carries the legs and the upper body (fixed links on
    base_link, merged into the root by pinocchio); gravity (0, 0, -g) with g from the raw YAML.
    The free-flyer configuration is (position, quaternion x y z w, joints), its velocity and
    acceleration (linear, angular) in the base's LOCAL frame, then the joints.
    """
    path = model_file or default_model_path()
    with open(path, encoding='utf-8') as stream:
        gravity = float(yaml.safe_load(stream)['gravity'])
    model = pin.buildModelFromXML(robot_urdf(load_model(path)), pin.JointModelFreeFlyer())
    model.gravity = pin.Motion(np.array([0.0, 0.0, -gravity]), np.zeros(3))
    return model


@dataclass(frozen=True)
class FreeFlyerReference:
    """
    Pinocchio's answers for N samples of the whole robot, base at the identity orientation.

    ``wrench`` (N, 6): the free-flyer part of ``rnea`` (force, moment about the base origin,
    LOCAL = base_link axes); ``com`` (N, 3); ``centroidal_wrench`` (N, 6): the external wrench
    from ``computeCentroidalMomentumTimeVariation`` (``dhg`` plus the weight, moment moved from
    the COM to the base origin); ``sole_velocity``, ``sole_acceleration`` (N, 2, 3): the soles'
    world velocity and classical acceleration (LOCAL_WORLD_ALIGNED); ``loaded`` (N, 18): ``rnea``
    with the foot wrenches as external forces (None without them), free-flyer part first.
    """

    wrench: np.ndarray
    com: np.ndarray
    centroidal_wrench: np.ndarray
    sole_velocity: np.ndarray
    sole_acceleration: np.ndarray
    loaded: np.ndarray = None


def free_flyer_state(model, joint_names, q, qd, qdd, base_velocity, base_acceleration):
    """
    Pinocchio (q (nq,), v (nv,), a (nv,)) of one sample, base at the origin, not rotating.

    ``q``, ``qd``, ``qdd`` (12,) in ``joint_names`` order; ``base_velocity`` and
    ``base_acceleration`` (3,) world (= LOCAL at the identity orientation). With zero angular
    velocity pinocchio's spatial base acceleration equals the classical one (the difference is
    ``w x v``).
    """
    qp, vp, ap = pin.neutral(model), np.zeros(model.nv), np.zeros(model.nv)
    vp[:3], ap[:3] = base_velocity, base_acceleration
    for name, x, xd, xdd in zip(joint_names, q, qd, qdd):
        joint = model.joints[model.getJointId(name)]
        qp[joint.idx_q], vp[joint.idx_v], ap[joint.idx_v] = x, xd, xdd
    return qp, vp, ap


def free_flyer_reference(model, joint_names, sole_frames, Q, QD, QDD, base_velocity,
                         base_acceleration, foot_wrenches=None, ankle_joints=None):
    """
    :class:`FreeFlyerReference` of N samples, one pinocchio call per quantity and sample.

    ``Q``, ``QD``, ``QDD`` (N, 12) in ``joint_names`` order; ``base_velocity``,
    ``base_acceleration`` (N, 3); ``sole_frames``: the two sole frame names (left, right);
    ``foot_wrenches`` (N, 2, 6): the ground's force and moment on each foot, moment about its
    sole point, world axes, applied to the joints ``ankle_joints`` (the two ankle_roll joints)
    as ``fext`` in each joint's local frame (``data.oMi``).
    """
    data = model.createData()
    frames = [model.getFrameId(name) for name in sole_frames]
    joints = [model.getJointId(name) for name in ankle_joints or ()]
    out = {key: [] for key in ('wrench', 'com', 'centroidal_wrench', 'sole_velocity',
                               'sole_acceleration', 'loaded')}
    mass = pin.computeTotalMass(model)
    weight = -mass * model.gravity.linear
    for k in range(len(Q)):
        q, v, a = free_flyer_state(model, joint_names, Q[k], QD[k], QDD[k], base_velocity[k],
                                   base_acceleration[k])
        out['wrench'].append(pin.rnea(model, data, q, v, a)[:6].copy())
        pin.forwardKinematics(model, data, q, v, a)
        pin.updateFramePlacements(model, data)
        world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        out['sole_velocity'].append([pin.getFrameVelocity(model, data, f, world).linear
                                     for f in frames])
        out['sole_acceleration'].append([pin.getFrameClassicalAcceleration(
            model, data, f, world).linear for f in frames])
        com = pin.centerOfMass(model, data, q).copy()
        out['com'].append(com)
        pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
        force = data.dhg.linear + weight
        out['centroidal_wrench'].append(np.concatenate(
            [force, data.dhg.angular + np.cross(com, force)]))
        if foot_wrenches is not None:
            fext = [pin.Force.Zero() for _ in range(model.njoints)]
            for f_id, j_id, w in zip(frames, joints, foot_wrenches[k]):
                sole = data.oMf[f_id].translation
                at_origin = pin.Force(w[:3], w[3:] + np.cross(sole, w[:3]))
                fext[j_id] = data.oMi[j_id].actInv(at_origin)
            out['loaded'].append(pin.rnea(model, data, q, v, a, fext).copy())
    arrays = {key: np.array(value, dtype=float) for key, value in out.items() if value}
    return FreeFlyerReference(**arrays)
