"""
Constants of one leg's Newton-Euler recursion, and the checks of the joint arrays it is given.

Pure numpy, no ROS. Frames, DH convention and units are those of :mod:`hubo_dynamics.rnea`. A
:class:`LegDynamics` is built once per leg (and per set of link masses) from a ``LegModel``; it
carries the leg's generated kernel (:mod:`hubo_dynamics.rnea_codegen`), which every function of
the core accepts in place of the ``LegModel``.
"""

from dataclasses import dataclass, field, replace

from hubo_description.model import load_model
import numpy as np

from .rnea_codegen import compile_kernel, sparse_constants

N_LINKS = 6
_EXACT = 1e-15  # |entry| below this in a constant rotation is a cos(90 deg) residue: set to 0


class DynamicsInputError(ValueError):
    """Joint arrays of the wrong shape or with non-finite values."""


@dataclass(frozen=True)
class LegDynamics:
    """
    Constants of one leg's recursion, precomputed from a :class:`LegModel`.

    Index k = 0..6 stands for DH row k+1 (joint k+1, row 7 = foot tip):
    ``R_alpha[k] = RotX(alpha_k)`` (3, 3), ``P[k] = kP_{k+1}`` [m] (the origin of frame k+1 in
    frame k, which does not depend on q: ``(a_k, -sin(alpha_k) d_{k+1}, cos(alpha_k) d_{k+1})``),
    ``theta_offset[k]`` [rad]. Per link i = 1..6 (index i-1): ``mass`` [kg], ``com`` = iPc_i [m],
    ``inertia`` = the inertia about the COM in frame i [kg m^2].
    """

    name: str
    joint_names: tuple
    R_alpha: np.ndarray
    P: np.ndarray
    theta_offset: np.ndarray
    mass: np.ndarray
    com: np.ndarray
    inertia: np.ndarray
    sparse: tuple = field(default=(), repr=False, compare=False)
    kernel: object = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        """Fold the constants into their sparse form and trace the leg's kernel from it."""
        sparse = sparse_constants(self.R_alpha, self.P, self.com, self.inertia, self.mass,
                                  self.theta_offset[N_LINKS])
        object.__setattr__(self, 'sparse', sparse)
        object.__setattr__(self, 'kernel', compile_kernel(sparse))

    @classmethod
    def from_leg(cls, leg, link_mass=None):
        """
        Build the constants of ``leg``; ``link_mass`` (6,) [kg] overrides the model's masses.

        The cylinder inertias follow the overriding masses (``leg.link_inertia()`` of the leg with
        the new masses).
        """
        if link_mass is not None:
            link_mass = np.asarray(link_mass, dtype=float)
            if link_mass.shape != (N_LINKS,) or not np.all(np.isfinite(link_mass)) \
                    or np.any(link_mass < 0.0):
                raise DynamicsInputError(f'link_mass must be 6 finite values >= 0: {link_mass}')
            leg = replace(leg, link_mass=link_mass)
        ca, sa = np.cos(leg.alpha), np.sin(leg.alpha)
        R_alpha = np.zeros((len(leg.alpha), 3, 3))
        R_alpha[:, 0, 0] = 1.0
        R_alpha[:, 1, 1], R_alpha[:, 1, 2] = ca, -sa
        R_alpha[:, 2, 1], R_alpha[:, 2, 2] = sa, ca
        R_alpha[np.abs(R_alpha) < _EXACT] = 0.0
        P = np.stack([leg.a, -R_alpha[:, 2, 1] * leg.d, R_alpha[:, 2, 2] * leg.d], axis=1)
        return cls(name=leg.name, joint_names=tuple(leg.joint_names), R_alpha=R_alpha, P=P,
                   theta_offset=np.array(leg.theta_offset, dtype=float),
                   mass=np.array(leg.link_mass, dtype=float),
                   com=np.array(leg.link_com, dtype=float), inertia=leg.link_inertia())


def as_leg_dynamics(leg):
    """Return ``leg`` if it is a :class:`LegDynamics`, else the one of the ``LegModel``."""
    return leg if isinstance(leg, LegDynamics) else LegDynamics.from_leg(leg)


def gravity_or_default(gravity):
    """Return ``gravity`` [m/s^2] as a float, or the model file's value when it is None."""
    return load_model().gravity if gravity is None else float(gravity)


def joint_samples(x, name):
    """Return ``x`` as N samples (N, 6) of one leg's joints; a (6,) array is N = 1."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[None, :]
    if x.ndim != 2 or x.shape[1] != N_LINKS:
        raise DynamicsInputError(f'{name} must have shape (N, 6), got {x.shape}')
    return x
