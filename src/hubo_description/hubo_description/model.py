"""
The HUBO FX-1 robot model: DH table, joint limits, link inertias, read from one YAML file.

Every package of the suite calls :func:`load_model`; the numbers live only in
``config/hubo_fx1.yaml`` (installed to ``share/hubo_description/config/``). Pure Python and numpy:
no ROS import, so the cores can be used and tested without a ROS installation.

Conventions: lengths [m], angles [rad], masses [kg], inertias [kg m^2]. Joint vectors are in DH
order (hip_yaw, hip_roll, hip_pitch, knee_pitch, ankle_pitch, ankle_roll). Frame ``dh_base`` is the
report's frame 0 (x left, y backward, z up); ``base_link`` is REP 103 (x forward, y left, z up).
"""

from dataclasses import dataclass
import functools
import os
from pathlib import Path

import numpy as np
import yaml

from . import registry

MODEL_FILE_ENV = 'HUBO_MODEL_FILE'
MODEL_FILE_NAME = 'hubo_fx1.yaml'


class ModelError(ValueError):
    """The model file is missing or inconsistent."""


@dataclass(frozen=True)
class LegModel:
    """
    One leg: modified-DH rows 1..7 (row 7 = fixed foot tip), limits and link inertias.

    Arrays of length 7 are indexed by DH row i-1 and hold alpha_{i-1} [rad], a_{i-1} [m], d_i [m]
    and theta_offset_i [rad]. Arrays of length 6 belong to the six actuated joints.
    """

    name: str
    joint_names: tuple
    alpha: np.ndarray
    a: np.ndarray
    d: np.ndarray
    theta_offset: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    link_mass: np.ndarray
    link_com: np.ndarray
    link_radius: np.ndarray
    link_length: np.ndarray
    link_axis: tuple
    prefix: str = ''

    @property
    def sole_frame(self):
        """Return the name of the foot-tip frame (DH frame 7), REP 120's ``l_sole``/``r_sole``."""
        return self.prefix + registry.SOLE_FRAME_SUFFIX

    @property
    def n_joints(self):
        """Return the number of actuated joints (6)."""
        return len(self.joint_names)

    def within_limits(self, q, tol=0.0):
        """Return True where all joints of ``q`` (..., 6) [rad] are in [lower-tol, upper+tol]."""
        q = np.asarray(q, dtype=float)
        return np.all((q >= self.lower - tol) & (q <= self.upper + tol), axis=-1)

    def link_inertia(self):
        """
        Return the link inertia tensors (6, 3, 3) [kg m^2] about each COM, in the link frame.

        The links are solid cylinders along ``link_axis``.

        I_axis = m r^2 / 2 and I_perp = m (3 r^2 + h^2) / 12 (report section E, assumption 2).
        """
        inertia = np.zeros((self.n_joints, 3, 3))
        cylinders = zip(self.link_mass, self.link_radius, self.link_length, self.link_axis)
        for i, (m, r, h, axis) in enumerate(cylinders):
            k = 'xyz'.index(axis)
            diag = np.full(3, m * (3.0 * r * r + h * h) / 12.0)
            diag[k] = 0.5 * m * r * r
            inertia[i] = np.diag(diag)
        return inertia


@dataclass(frozen=True)
class Body:
    """
    A rigid body fixed to base_link (upper body, issue 15): a solid box of ``size`` (3,) [m].

    ``mass`` [kg]; ``com`` (3,) [m] in base_link.
    """

    name: str
    mass: float
    size: np.ndarray
    com: np.ndarray

    @property
    def inertia(self):
        """
        Return the inertia tensor (3, 3) [kg m^2] about the COM, base_link axes (solid box).

        >>> Body('b', 12.0, np.array([1.0, 2.0, 3.0]), np.zeros(3)).inertia.diagonal().tolist()
        [13.0, 10.0, 5.0]
        """
        x2, y2, z2 = np.square(self.size)
        return np.diag([y2 + z2, x2 + z2, x2 + y2]) * self.mass / 12.0


@dataclass(frozen=True)
class Sole:
    """The sole rectangle under each foot tip (Table 1) and the contact tolerance, all [m]."""

    width: float
    length: float
    contact_tolerance: float


@dataclass(frozen=True)
class RobotModel:
    """Both legs plus the suite-wide constants of the model file."""

    legs: dict
    joint_names: tuple
    R_base_link_dh_base: np.ndarray
    p_base_link_dh_base: np.ndarray
    gravity: float
    vibration_plant: dict
    named_poses: dict
    source: Path
    bodies: tuple = ()
    sole: Sole = None

    def leg(self, name):
        """Return the :class:`LegModel` named ``'left'`` or ``'right'``; KeyError otherwise."""
        try:
            return self.legs[name]
        except KeyError:
            expected = ', '.join(registry.LEGS)
            raise KeyError(f'unknown leg {name!r}: expected one of {expected}') from None

    @property
    def T_base_link_dh_base(self):
        """Homogeneous transform (4, 4) mapping dh_base coordinates to base_link coordinates."""
        T = np.eye(4)
        T[:3, :3] = self.R_base_link_dh_base
        T[:3, 3] = self.p_base_link_dh_base
        return T


def default_model_path():
    """Locate the model file: $HUBO_MODEL_FILE, the source tree, then the installed share/."""
    return _default_model_path(os.environ.get(MODEL_FILE_ENV))


@functools.lru_cache(maxsize=8)
def _default_model_path(env):
    # Cached per value of $HUBO_MODEL_FILE: the file-system lookups cost about 40 us, which
    # matters for callers (the IK solver) that call load_model() once per request.
    if env:
        return Path(env)
    source_tree = Path(__file__).resolve().parents[1] / 'config' / MODEL_FILE_NAME
    if source_tree.is_file():
        return source_tree
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory('hubo_description')) / 'config' / MODEL_FILE_NAME
    except Exception as exc:  # noqa: B902 - any lookup failure means the same thing here
        raise ModelError(
            f'cannot find {MODEL_FILE_NAME}: set {MODEL_FILE_ENV} or install hubo_description '
            f'({exc})') from exc


def rpy_to_matrix(roll, pitch, yaw):
    """Rotation matrix Rz(yaw) Ry(pitch) Rx(roll) for fixed-axis roll, pitch, yaw [rad]."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    R = rz @ ry @ rx
    # Exact multiples of 90 deg give exact matrices (no 6e-17 residue in the frame change).
    return np.where(np.abs(R) < 1e-15, 0.0, R)


def _build_leg(raw, name):
    leg_raw = raw['legs'][name]
    rows = raw['dh']
    if len(rows) != 7 or not rows[-1].get('fixed', False):
        raise ModelError('the DH table must have 7 rows, the last one the fixed foot tip')
    joints = [row['joint'] for row in rows[:-1]]
    sign = float(leg_raw['lateral_sign'])
    alpha = np.deg2rad([float(row['alpha_deg']) for row in rows])
    a = np.array([float(row['a']) * (sign if row.get('lateral') else 1.0) for row in rows])
    d = np.array([float(row['d']) for row in rows])
    offset = np.deg2rad([float(row['theta_offset_deg']) for row in rows])

    limits = raw['joint_limits_deg']
    mirror = set(limits.get('mirror_for_left', ()))
    lower, upper = [], []
    for joint in joints:
        lo, hi = (float(v) for v in limits[registry.LEG_RIGHT][joint])
        if name == registry.LEG_LEFT and joint in mirror:
            lo, hi = -hi, -lo
        if not lo < hi:
            raise ModelError(f'{name} {joint}: lower limit {lo} not below upper {hi}')
        lower.append(lo)
        upper.append(hi)

    links = raw['links']
    if [link['joint'] for link in links] != joints:
        raise ModelError('links must list the six joints in DH order')
    return LegModel(
        name=name,
        joint_names=tuple(leg_raw['prefix'] + j for j in joints),
        alpha=alpha, a=a, d=d, theta_offset=offset,
        lower=np.deg2rad(lower), upper=np.deg2rad(upper),
        link_mass=np.array([float(link['mass']) for link in links]),
        link_com=np.array([[float(c) for c in link['com']] for link in links]),
        link_radius=np.array([float(link['radius']) for link in links]),
        link_length=np.array([float(link['length']) for link in links]),
        link_axis=tuple(link['axis'] for link in links),
        prefix=leg_raw['prefix'],
    )


@functools.lru_cache(maxsize=8)
def _load_cached(path):
    with open(path, encoding='utf-8') as stream:
        raw = yaml.safe_load(stream)
    legs = {name: _build_leg(raw, name) for name in registry.LEGS}
    frame = raw['frames']['base_link_from_dh_base']
    return RobotModel(
        legs=legs,
        joint_names=sum((legs[name].joint_names for name in registry.LEGS), ()),
        R_base_link_dh_base=rpy_to_matrix(*np.deg2rad(frame['rpy_deg'])),
        p_base_link_dh_base=np.array(frame['xyz'], dtype=float),
        gravity=float(raw['gravity']),
        vibration_plant={axis: {k: float(v) for k, v in coeffs.items()}
                         for axis, coeffs in raw['vibration_plant'].items()},
        named_poses={k: np.array(v, dtype=float) for k, v in raw['named_poses'].items()},
        source=Path(path),
        bodies=tuple(Body(name=b['name'], mass=float(b['mass']),
                          size=np.array(b['size'], dtype=float),
                          com=np.array(b['com'], dtype=float)) for b in raw.get('bodies', ())),
        sole=Sole(**{k: float(raw['sole'][k]) for k in ('width', 'length', 'contact_tolerance')})
        if 'sole' in raw else None,
    )


def load_model(path=None):
    """
    Load (and cache) the robot model from ``path`` or :func:`default_model_path`.

    >>> model = load_model()
    >>> model.joint_names[:2]
    ('l_hip_yaw', 'l_hip_roll')
    >>> round(float(model.leg('right').a[0]), 3)
    -0.125
    """
    return _load_cached(str(Path(path) if path else default_model_path()))
