"""
Newton-Euler joint torques of both legs of the HUBO FX-1, in the suite's joint order.

Pure numpy, no ROS. Each leg is the recursion of :mod:`hubo_dynamics.rnea` (``rnea_batch``);
suite order = ``RobotModel.joint_names``: the left leg's six joints in DH order, then the right's
(``registry.LEGS``). Units: q [rad], qd [rad/s], qdd [rad/s^2], gravity [m/s^2], tau [N m].
"""

from hubo_description import registry
import numpy as np

from .leg_dynamics import DynamicsInputError, LegDynamics, N_LINKS
from .rnea import rnea_batch


def robot_dynamics(model, link_masses=None):
    """
    ``{'left': LegDynamics, 'right': LegDynamics}`` of a :class:`RobotModel`.

    ``link_masses``: optional ``{'left': (6,), 'right': (6,)}`` [kg] overriding the model file.
    """
    link_masses = link_masses or {}
    return {name: LegDynamics.from_leg(model.leg(name), link_masses.get(name))
            for name in registry.LEGS}


def rnea_robot(model, Q, QD, QDD, gravity=None, legs=None):
    """
    Torques (N, 12) [N m] of both legs for joint arrays (N, 12) in suite order.

    Suite order = ``model.joint_names`` (left leg's six joints in DH order, then the right's).
    ``legs``: precomputed :func:`robot_dynamics` (default: from the model file). Gravity default:
    ``model.gravity``. (12,) inputs give a (1, 12) result.

    >>> from hubo_description.model import load_model
    >>> q = [0, 0, 0.5, 0, 0, 0] + [0, 0, -0.5, 0, 0, 0]
    >>> np.round(rnea_robot(load_model(), q, [0] * 12, [0] * 12)[0, [2, 8]], 6).tolist()
    [73.682824, -73.682824]
    """
    legs = legs or robot_dynamics(model)
    g = model.gravity if gravity is None else gravity
    arrays = []
    for x, name in ((Q, 'Q'), (QD, 'QD'), (QDD, 'QDD')):
        x = np.asarray(x, dtype=float)
        x = x[None, :] if x.ndim == 1 else x
        if x.ndim != 2 or x.shape[1] != 2 * N_LINKS:
            raise DynamicsInputError(f'{name} must have shape (N, 12), got {x.shape}')
        arrays.append(x)
    parts = []
    for k, name in enumerate(registry.LEGS):
        cols = slice(k * N_LINKS, (k + 1) * N_LINKS)
        parts.append(rnea_batch(legs[name], *(x[:, cols] for x in arrays), gravity=g))
    return np.concatenate(parts, axis=1)
