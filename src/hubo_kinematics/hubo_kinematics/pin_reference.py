"""
Independent pinocchio model of the legs, for tests and benchmarks only (not used by the core).

Built from the *raw* numbers of the model file (``yaml.safe_load``, not :func:`load_model`) with
pinocchio's own SE3 and rotation utilities, so it shares no code with the DH functions of
:mod:`hubo_kinematics.kinematics`: each revolute-Z joint i is placed at
``RotX(alpha_{i-1}) TransX(a_{i-1}) TransZ(d_i) RotZ(theta_offset_i)`` relative to joint i-1
(RotZ and TransZ commute), and the foot tip is an operational frame placed the same way with
row 7. Lateral sign and the left-leg mirroring of the limits are re-applied here from the YAML.
Imports pinocchio lazily (a test dependency).
"""

import math

from hubo_description import registry
from hubo_description.model import default_model_path
import numpy as np
import yaml

FOOT_FRAME = 'foot_tip'


def raw_model(path=None):
    """Return the model file as plain Python data."""
    with open(path or default_model_path(), encoding='utf-8') as stream:
        return yaml.safe_load(stream)


def raw_limits(raw, leg):
    """(lower, upper) [rad] of ``leg`` from the raw YAML, mirrored for the left leg."""
    table = raw['joint_limits_deg']
    mirror = set(table['mirror_for_left'])
    lower, upper = [], []
    for row in raw['dh'][:6]:
        lo, hi = table[registry.LEG_RIGHT][row['joint']]
        if leg == registry.LEG_LEFT and row['joint'] in mirror:
            lo, hi = -hi, -lo
        lower.append(math.radians(lo))
        upper.append(math.radians(hi))
    return np.array(lower), np.array(upper)


def build_leg_model(leg, path=None):
    """Return ``(pin.Model, foot_frame_id)`` of one leg, built from the raw YAML numbers."""
    import pinocchio as pin

    raw = raw_model(path)
    sign = float(raw['legs'][leg]['lateral_sign'])
    prefix = raw['legs'][leg]['prefix']
    model = pin.Model()
    model.name = f'hubo_fx1_{leg}_leg'

    def placement(row):
        a = float(row['a']) * (sign if row.get('lateral') else 1.0)
        rot_x = pin.SE3(pin.utils.rotate('x', math.radians(float(row['alpha_deg']))),
                        np.zeros(3))
        trans = pin.SE3(np.eye(3), np.array([a, 0.0, float(row['d'])]))
        rot_z = pin.SE3(pin.utils.rotate('z', math.radians(float(row['theta_offset_deg']))),
                        np.zeros(3))
        return rot_x * trans * rot_z

    parent = 0
    for row in raw['dh'][:6]:
        parent = model.addJoint(parent, pin.JointModelRZ(), placement(row), prefix + row['joint'])
    lower, upper = raw_limits(raw, leg)
    model.lowerPositionLimit = lower
    model.upperPositionLimit = upper
    foot = model.addFrame(pin.Frame(FOOT_FRAME, parent, 0, placement(raw['dh'][6]),
                                    pin.FrameType.OP_FRAME))
    return model, foot


class PinLeg:
    """A pinocchio leg with its data: FK pose and position Jacobian of the foot tip."""

    def __init__(self, leg, path=None):
        import pinocchio as pin
        self.pin = pin
        self.model, self.foot = build_leg_model(leg, path)
        self.data = self.model.createData()

    def foot_pose(self, q):
        """T_dh_base_foot (4, 4) of configuration ``q`` (6,) [rad]."""
        self.pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return self.data.oMf[self.foot].homogeneous.copy()

    def jacobian(self, q):
        """Position Jacobian (3, 6) [m/rad] of the foot tip in dh_base."""
        pin = self.pin
        J = pin.computeFrameJacobian(self.model, self.data, np.asarray(q, dtype=float), self.foot,
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return J[:3].copy()

    def solve_ik_dls(self, target, q0, eps=1e-6, it_max=1000, dt=1e-1, damp=1e-12):
        """
        Pinocchio's classic damped-least-squares IK example loop, position only.

        Returns ``(q, position_error [m], iterations)``; no joint-limit handling (like the
        example), so callers check the limits themselves.
        """
        pin = self.pin
        model, data, foot = self.model, self.data, self.foot
        q = np.array(q0, dtype=float)
        target = np.asarray(target, dtype=float)
        eye = np.eye(3)
        for i in range(it_max):
            pin.framesForwardKinematics(model, data, q)
            err = data.oMf[foot].translation - target
            norm = float(np.linalg.norm(err))
            if norm < eps:
                return q, norm, i
            J = pin.computeFrameJacobian(model, data, q, foot,
                                         pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
            v = -J.T @ np.linalg.solve(J @ J.T + damp * eye, err)
            q = pin.integrate(model, q, v * dt)
        pin.framesForwardKinematics(model, data, q)
        return q, float(np.linalg.norm(data.oMf[foot].translation - target)), it_max
