"""
The URDF of the HUBO FX-1 legs, generated from the model file (no number written here).

Pure Python (numpy, the standard library's XML writer). The tree:

* ``base_link`` (REP 103: x forward, y left, z up), the root; a fixed joint ``dh_base_joint``
  to ``dh_base``, the report's frame 0 (x left, y backward, z up; ``frames.base_link_from_dh_base``
  of the model file);
* per leg, six revolute joints with the suite's names (``l_hip_yaw`` ... ``r_ankle_roll``),
  each joint's origin the constant part of its modified-DH row,
  ``RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_offset_i) TransZ(d_i)``, its axis z, so that the
  child link ``<joint>_link`` is DH frame i (``RotZ(q_i)`` commutes with ``TransZ(d_i)``);
  lower/upper from Table 2;
* a fixed joint per leg from the last link to the foot tip, DH row 7: the frames ``l_sole`` and
  ``r_sole`` (REP 120's names).

Each link carries the model file's solid cylinder (report section E, assumption 2): mass,
centre, the inertia of :meth:`LegModel.link_inertia` about the centre in the link frame, and the
same cylinder as visual and collision geometry. The report gives no motor limits: ``effort`` and
``velocity`` are 0 (URDF requires the attributes; 0 says "not given").

Usage: ``robot_urdf()`` returns the text; ``python -m hubo_description.urdf`` (console script
``hubo_urdf``) writes it to stdout; the package installs it as ``share/hubo_description/urdf/
hubo_fx1.urdf``.
"""

import argparse
import math
import sys
from xml.etree import ElementTree

from hubo_description import registry
from hubo_description.model import load_model
import numpy as np

URDF_FILE_NAME = 'hubo_fx1.urdf'
DH_BASE_JOINT = 'dh_base_joint'
# Rotation (roll, pitch, yaw) [rad] taking a URDF cylinder's z axis onto the link axis.
_CYLINDER_RPY = {'x': (0.0, math.pi / 2, 0.0), 'y': (-math.pi / 2, 0.0, 0.0), 'z': (0.0, 0.0, 0.0)}


def _rot_x(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def dh_origin(alpha, a, theta_offset, d):
    """
    Return (R (3, 3), p (3,)) of ``RotX(alpha) TransX(a) RotZ(theta_offset) TransZ(d)``.

    >>> R, p = dh_origin(0.0, 0.5, math.pi / 2, 0.25)
    >>> np.round(R @ [1.0, 0.0, 0.0], 12).tolist(), p.tolist()
    ([0.0, 1.0, 0.0], [0.5, 0.0, 0.25])
    """
    R = _rot_x(alpha) @ _rot_z(theta_offset)
    p = _rot_x(alpha) @ np.array([a, 0.0, 0.0]) + R @ np.array([0.0, 0.0, d])
    return R, p


def matrix_to_rpy(R):
    """
    Return URDF's (roll, pitch, yaw) [rad] of rotation ``R``: ``R = RotZ(y) RotY(p) RotX(r)``.

    >>> [round(x, 12) + 0.0 for x in matrix_to_rpy(_rot_z(0.3) @ _rot_x(0.2))]
    [0.2, 0.0, 0.3]
    """
    R = np.asarray(R, dtype=float)
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if math.hypot(R[0, 0], R[1, 0]) < 1e-12:         # pitch = +-90 deg: roll and yaw share an axis
        return math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0
    return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])


def _text(values):
    return ' '.join(repr(float(v) + 0.0) for v in values)   # + 0.0: no '-0.0'


def _origin(parent, R=None, p=(0.0, 0.0, 0.0), rpy=None):
    rpy = matrix_to_rpy(R) if rpy is None else rpy
    ElementTree.SubElement(parent, 'origin', xyz=_text(p), rpy=_text(rpy))


def _joint(robot, name, kind, parent, child, R, p):
    joint = ElementTree.SubElement(robot, 'joint', name=name, type=kind)
    _origin(joint, R, p)
    ElementTree.SubElement(joint, 'parent', link=parent)
    ElementTree.SubElement(joint, 'child', link=child)
    return joint


def _inertial(link, mass, com, inertia):
    inertial = ElementTree.SubElement(link, 'inertial')
    _origin(inertial, p=com, rpy=(0.0, 0.0, 0.0))
    ElementTree.SubElement(inertial, 'mass', value=repr(float(mass)))
    ElementTree.SubElement(inertial, 'inertia', **{
        key: repr(float(inertia[i, j])) for key, (i, j) in (
            ('ixx', (0, 0)), ('ixy', (0, 1)), ('ixz', (0, 2)), ('iyy', (1, 1)), ('iyz', (1, 2)),
            ('izz', (2, 2)))})


def _cylinder_link(robot, name, mass, com, inertia, radius, length, axis):
    link = ElementTree.SubElement(robot, 'link', name=name)
    _inertial(link, mass, com, inertia)
    for kind in ('visual', 'collision'):
        element = ElementTree.SubElement(link, kind)
        _origin(element, p=com, rpy=_CYLINDER_RPY[axis])
        geometry = ElementTree.SubElement(element, 'geometry')
        ElementTree.SubElement(geometry, 'cylinder', radius=repr(float(radius)),
                               length=repr(float(length)))


def link_name(joint_name):
    """Return the URDF link rigid with DH frame i of joint ``joint_name``: ``<joint>_link``."""
    return f'{joint_name}_link'


def robot_urdf(model=None):
    """Return the URDF text (str) of both legs of ``model`` (default: the model file)."""
    model = model or load_model()
    robot = ElementTree.Element('robot', name='hubo_fx1')
    robot.append(ElementTree.Comment(
        f' Generated by hubo_description.urdf from {model.source.name}: do not edit. '))
    ElementTree.SubElement(robot, 'link', name=registry.FRAME_BASE_LINK)
    ElementTree.SubElement(robot, 'link', name=registry.FRAME_DH_BASE)
    _joint(robot, DH_BASE_JOINT, 'fixed', registry.FRAME_BASE_LINK, registry.FRAME_DH_BASE,
           model.R_base_link_dh_base, model.p_base_link_dh_base)
    # The upper body (issue 15): fixed to base_link, so a fixed-base model ignores it and a
    # free-flyer model (pinocchio merges fixed links into their parent) carries it on the base.
    for body in model.bodies:
        _inertial(ElementTree.SubElement(robot, 'link', name=body.name), body.mass, body.com,
                  body.inertia)
        _joint(robot, f'{body.name}_joint', 'fixed', registry.FRAME_BASE_LINK, body.name,
               np.eye(3), (0.0, 0.0, 0.0))
    for side in registry.LEGS:
        leg = model.leg(side)
        inertia = leg.link_inertia()
        parent = registry.FRAME_DH_BASE
        for i, name in enumerate(leg.joint_names):
            R, p = dh_origin(leg.alpha[i], leg.a[i], leg.theta_offset[i], leg.d[i])
            child = link_name(name)
            joint = _joint(robot, name, 'revolute', parent, child, R, p)
            ElementTree.SubElement(joint, 'axis', xyz='0.0 0.0 1.0')
            ElementTree.SubElement(joint, 'limit', lower=repr(float(leg.lower[i])),
                                   upper=repr(float(leg.upper[i])), effort='0.0', velocity='0.0')
            _cylinder_link(robot, child, leg.link_mass[i], leg.link_com[i], inertia[i],
                           leg.link_radius[i], leg.link_length[i], leg.link_axis[i])
            parent = child
        last = len(leg.joint_names)
        R, p = dh_origin(leg.alpha[last], leg.a[last], leg.theta_offset[last], leg.d[last])
        ElementTree.SubElement(robot, 'link', name=leg.sole_frame)
        _joint(robot, f'{leg.sole_frame}_joint', 'fixed', parent, leg.sole_frame, R, p)
    ElementTree.indent(robot)
    return '<?xml version="1.0"?>\n' + ElementTree.tostring(robot, encoding='unicode') + '\n'


def main(argv=None):
    """Console script ``hubo_urdf``: write the URDF to stdout (or to ``--output FILE``)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--output', '-o', help='write to this file instead of stdout')
    args = parser.parse_args(argv)
    text = robot_urdf()
    if args.output:
        with open(args.output, 'w', encoding='utf-8') as stream:
            stream.write(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
