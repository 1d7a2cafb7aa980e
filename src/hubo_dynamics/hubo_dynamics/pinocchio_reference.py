"""
Pinocchio model of one leg built straight from the model YAML: the tests' and bench's reference.

A code path separate from :mod:`hubo_dynamics.rnea` and ``hubo_description.model``: it reads the
raw YAML itself, places revolute-Z joints with pinocchio ``SE3`` products of the raw DH numbers
and builds the link inertias with ``pin.Inertia.FromCylinder`` (cylinder along z) rotated onto the
link axis. Only the tests and ``bench/dynamics`` import it (pinocchio is a test dependency).
"""

from hubo_description.model import default_model_path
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
