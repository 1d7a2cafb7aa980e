"""
Recursive Newton-Euler joint torques of one HUBO FX-1 leg (report section E, Craig's form).

Pure numpy, no ROS. Every quantity of link ``i`` is expressed in its own DH frame ``i`` (Craig's
modified DH, ``T_{i-1,i} = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_offset_i + q_i)
TransZ(d_i)``), frame 0 = ``dh_base`` (x left, y backward, z up), frame 7 = the fixed foot tip.

Assumptions of the report (section E): the base (frame 0) does not move; gravity is entered as a
base linear acceleration of ``+g`` along frame-0 z (``0vdot_0 = (0, 0, g)``); the links are solid
cylinders (``LegModel.link_inertia()``); frame 7 carries no mass and no external force acts on the
foot (``7f_7 = 7n_7 = 0``).

Outward, i = 0..6 (``iR_{i+1}`` and ``iP_{i+1}`` come from DH row i+1; ``R^T`` below is
``{i+1}R_i``)::

    w_{i+1}    = R^T w_i + qd_{i+1} Z
    wd_{i+1}   = R^T wd_i + (R^T w_i) x qd_{i+1} Z + qdd_{i+1} Z
    vd_{i+1}   = R^T (wd_i x P_{i+1} + w_i x (w_i x P_{i+1}) + vd_i)
    vdc_{i+1}  = wd_{i+1} x Pc_{i+1} + w_{i+1} x (w_{i+1} x Pc_{i+1}) + vd_{i+1}
    F_{i+1}    = m_{i+1} vdc_{i+1}
    N_{i+1}    = Ic_{i+1} wd_{i+1} + w_{i+1} x Ic_{i+1} w_{i+1}

Inward, i = 7..1::

    f_i   = R f_{i+1} + F_i
    n_i   = N_i + R n_{i+1} + Pc_i x F_i + P_{i+1} x R f_{i+1}
    tau_i = n_i . Z

Units: q [rad], qd [rad/s], qdd [rad/s^2], gravity [m/s^2], tau [N m].
"""

from dataclasses import dataclass, field, replace
import math

from hubo_description import registry
from hubo_description.model import load_model
import numpy as np

N_LINKS = 6
BATCH_CHUNK = 4096  # samples per pass of rnea_batch: (N,) work arrays of 32 kB stay in cache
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
        """Fold the constants into the sparse form of :func:`_recursion` and trace its kernel."""
        def skew(p):
            return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])
        rows = tuple((_sparse(R.T), _sparse(R), _sparse(-skew(p)), _sparse(skew(p)))
                     for R, p in zip(self.R_alpha, self.P))
        links = tuple((_sparse(-skew(c)), _sparse(skew(c)), _sparse(inertia), float(m))
                      for c, inertia, m in zip(self.com, self.inertia, self.mass))
        theta_7 = self.theta_offset[N_LINKS]
        foot = (float(np.cos(theta_7)), float(np.sin(theta_7)))
        object.__setattr__(self, 'sparse', (rows, links, foot))
        object.__setattr__(self, 'kernel', _compile(self.sparse))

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


def _as_dynamics(leg):
    return leg if isinstance(leg, LegDynamics) else LegDynamics.from_leg(leg)


def _default_gravity(gravity):
    return load_model().gravity if gravity is None else float(gravity)


def _rot_z(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def rnea(leg, q, qd, qdd, gravity=None):
    """
    Joint torques (6,) [N m] of one leg for one sample, the report's recursion as written.

    ``leg``: a :class:`LegModel` or :class:`LegDynamics`; ``q``, ``qd``, ``qdd`` (6,) in DH order
    [rad, rad/s, rad/s^2]; ``gravity`` [m/s^2] (None: the model file's value, 9.80665).

    Worked example (model file masses, right leg, g = 9.80665): q3 = 0.5 rad tilts the straight
    leg about the hip-pitch axis. Each pitch joint holds the weight moment of the links below it,
    hip pitch ``g sin(0.5) (12*0.23 + 8*(0.46+0.2335) + 2*0.927 + 5*(0.927+0.175)) = 73.682824``,
    knee ``g sin(0.5) (8*0.2335 + 2*0.467 + 5*0.642) = 28.265769``, ankle
    ``g sin(0.5) 5*0.175 = 4.113864``; yaw and the roll joints (axes in the plane of the tilt)
    carry nothing.

    >>> from hubo_description.model import load_model
    >>> tau = rnea(load_model().leg('right'), [0, 0, 0.5, 0, 0, 0], [0] * 6, [0] * 6)
    >>> [round(float(t), 6) + 0.0 for t in tau]
    [0.0, 0.0, 73.682824, 28.265769, 4.113864, 0.0]
    """
    dyn = _as_dynamics(leg)
    q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
    g = _default_gravity(gravity)
    z = np.array([0.0, 0.0, 1.0])
    qdot = np.append(qd, 0.0)  # row 7 (foot tip) is fixed
    qddot = np.append(qdd, 0.0)
    theta = dyn.theta_offset + np.append(q, 0.0)
    R = [dyn.R_alpha[k] @ _rot_z(theta[k]) for k in range(N_LINKS + 1)]  # R[k] = kR_{k+1}

    w, wd, vd = np.zeros(3), np.zeros(3), np.array([0.0, 0.0, g])
    F, N = [], []
    for i in range(N_LINKS):  # outward i: 0 -> 5 gives links 1..6 (link 7 is massless)
        Rt, P = R[i].T, dyn.P[i]
        w_next = Rt @ w + qdot[i] * z
        wd_next = Rt @ wd + _cross(Rt @ w, qdot[i] * z) + qddot[i] * z
        vd = Rt @ (_cross(wd, P) + _cross(w, _cross(w, P)) + vd)
        w, wd = w_next, wd_next
        pc, inertia = dyn.com[i], dyn.inertia[i]
        vdc = _cross(wd, pc) + _cross(w, _cross(w, pc)) + vd
        F.append(dyn.mass[i] * vdc)
        N.append(inertia @ wd + _cross(w, inertia @ w))

    f, n = np.zeros(3), np.zeros(3)  # 7f_7 = 7n_7 = 0: no mass, no external force on the foot
    tau = np.zeros(N_LINKS)
    for i in range(N_LINKS - 1, -1, -1):  # inward i: 7 -> 1 (link i+1 here)
        Rf = R[i + 1] @ f
        n = N[i] + R[i + 1] @ n + _cross(dyn.com[i], F[i]) + _cross(dyn.P[i + 1], Rf)
        f = Rf + F[i]
        tau[i] = n @ z
    return tau


# ----------------------------------------------------------------------------------------------
# Vectorised core: the same recursion on N samples at once. A vector is a tuple of three (N,)
# arrays (x, y, z); a constant matrix multiplies only its non-zero entries, so the 0/+-90 deg
# alphas of the DH table cost no multiplications.

def _sparse(M):
    """Return constant M (3, 3) as rows of (column, coefficient) pairs of its non-zero entries."""
    return tuple(tuple((j, float(m)) for j, m in enumerate(row) if m != 0.0)
                 for row in np.asarray(M, dtype=float))


def _const_matvec(M, v):
    """Multiply sparse constant ``M`` (:func:`_sparse`) and v (tuple of 3 arrays or floats)."""
    out = []
    for row in M:
        acc = None
        for j, m in row:
            term = v[j] if m == 1.0 else (-v[j] if m == -1.0 else m * v[j])
            acc = term if acc is None else acc + term
        out.append(0.0 if acc is None else acc)
    return tuple(out)


def _cross_v(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _cross_const(a, p):
    """Return a x p for a vector a and a constant p given as the sparse matrix of (-p)x."""
    return _const_matvec(p, a)


def _const_cross(p, a):
    """Return p x a for a constant p given as the sparse matrix of (p)x and a vector a."""
    return _const_matvec(p, a)


def _add(*vectors):
    return tuple(sum(parts[1:], parts[0]) for parts in zip(*vectors))


def _rz_t(c, s, v):
    """Return RotZ(theta)^T v with c = cos(theta), s = sin(theta) (N,)."""
    return (c * v[0] + s * v[1], c * v[1] - s * v[0], v[2])


def _rz(c, s, v):
    """Return RotZ(theta) v."""
    return (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


def _as_batch(x, name):
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[None, :]
    if x.ndim != 2 or x.shape[1] != N_LINKS:
        raise DynamicsInputError(f'{name} must have shape (N, 6), got {x.shape}')
    return x


def rnea_batch(leg, Q, QD, QDD, gravity=None):
    """
    Joint torques (N, 6) [N m] of one leg for N samples (N, 6) of (q, qd, qdd), vectorised.

    Same recursion, constants and units as :func:`rnea`; each link costs a fixed number of numpy
    operations on (N,) arrays. 1-D inputs (6,) are taken as N = 1 and give a (1, 6) result.

    >>> from hubo_description.model import load_model
    >>> leg = load_model().leg('right')
    >>> tau = rnea_batch(leg, [[0, 0, 0.5, 0, 0, 0], [0] * 6], [[0] * 6] * 2, [[0] * 6] * 2)
    >>> np.round(tau[:, 2:5], 6).tolist()
    [[73.682824, 28.265769, 4.113864], [0.0, 0.0, 0.0]]
    """
    dyn = _as_dynamics(leg)
    Q, QD, QDD = (_as_batch(x, name) for x, name in ((Q, 'Q'), (QD, 'QD'), (QDD, 'QDD')))
    if not Q.shape == QD.shape == QDD.shape:
        raise DynamicsInputError(f'Q, QD, QDD shapes differ: {Q.shape} {QD.shape} {QDD.shape}')
    g = _default_gravity(gravity)
    tau = np.empty(Q.shape)
    for start in range(0, Q.shape[0], BATCH_CHUNK):  # chunks keep the arrays in cache
        rows = slice(start, start + BATCH_CHUNK)
        theta = Q[rows].T + dyn.theta_offset[:N_LINKS, None]
        out = dyn.kernel(*np.cos(theta), *np.sin(theta), *np.ascontiguousarray(QD[rows].T),
                         *np.ascontiguousarray(QDD[rows].T), g)
        tau[rows] = np.stack(np.broadcast_arrays(*out), axis=1)
    return tau


def rnea_fast(leg, q, qd, qdd, gravity=None):
    """
    Joint torques (6,) [N m] of one sample, computed on Python floats (no numpy per step).

    The kernel of :func:`rnea_batch` run on scalars: much faster than :func:`rnea` for one sample
    (see bench/dynamics), which is what a 1 kHz stream needs. Same arguments and units as
    :func:`rnea`.

    >>> from hubo_description.model import load_model
    >>> tau = rnea_fast(load_model().leg('right'), [0, 0, 0.5, 0, 0, 0], [0] * 6, [0] * 6)
    >>> round(float(tau[2]), 6)
    73.682824
    """
    dyn = _as_dynamics(leg)
    theta = [float(t) for t in np.add(dyn.theta_offset[:N_LINKS], q)]
    if len(theta) != N_LINKS or len(qd) != N_LINKS or len(qdd) != N_LINKS:
        raise DynamicsInputError('q, qd, qdd must have 6 values each')
    tau = dyn.kernel(*[math.cos(t) for t in theta], *[math.sin(t) for t in theta],
                     *[float(x) for x in qd], *[float(x) for x in qdd], _default_gravity(gravity))
    return np.array(tau, dtype=float)


class _Sym:
    """
    A scalar traced through :func:`_recursion` to write its straight-line code (:func:`_compile`).

    Every operation on a ``_Sym`` appends one assignment to ``lines`` and returns the new
    temporary. Operations with the constants 0, 1 and -1 are folded (exact for finite inputs),
    so the sparse DH constants cost nothing in the generated code.
    """

    __slots__ = ('name', 'lines')

    def __init__(self, name, lines):
        self.name, self.lines = name, lines

    def _emit(self, expr):
        name = f't{len(self.lines)}'
        self.lines.append(f'    {name} = {expr}')
        return _Sym(name, self.lines)

    @staticmethod
    def ref(x):
        """Source text of a traced value or a constant."""
        return x.name if isinstance(x, _Sym) else repr(float(x))

    def __add__(self, other):
        if not isinstance(other, _Sym) and other == 0.0:
            return self
        return self._emit(f'{self.name} + {_Sym.ref(other)}')

    __radd__ = __add__

    def __sub__(self, other):
        if not isinstance(other, _Sym) and other == 0.0:
            return self
        return self._emit(f'{self.name} - {_Sym.ref(other)}')

    def __rsub__(self, other):
        if other == 0.0:
            return -self
        return self._emit(f'{_Sym.ref(other)} - {self.name}')

    def __mul__(self, other):
        if not isinstance(other, _Sym):
            if other == 0.0:
                return 0.0
            if other == 1.0:
                return self
            if other == -1.0:
                return -self
        return self._emit(f'{self.name} * {_Sym.ref(other)}')

    __rmul__ = __mul__

    def __neg__(self):
        return self._emit(f'-{self.name}')


def _compile(sparse):
    """
    Straight-line Python function of :func:`_recursion` for the constants ``sparse``.

    Signature ``kernel(c1..c6, s1..s6, qd1..qd6, qdd1..qdd6, g) -> 6 torques``, with ``c``, ``s``
    the cosines and sines of theta_i; works on floats and on (N,) arrays alike. The trace removes
    the Python loops and the zero products of the generic recursion (about 3x faster).
    """
    lines = []
    args = [f'{kind}{i + 1}' for kind in ('c', 's', 'qd', 'qdd') for i in range(N_LINKS)]
    syms = [_Sym(a, lines) for a in args]
    k = N_LINKS
    tau = _recursion(sparse, syms[:k], syms[k:2 * k], syms[2 * k:3 * k], syms[3 * k:],
                     _Sym('g', lines))
    source = '\n'.join([f'def kernel({", ".join(args)}, g):', *lines,
                        f'    return ({", ".join(_Sym.ref(t) for t in tau)},)', ''])
    namespace = {}
    exec(compile(source, '<hubo_dynamics.rnea generated kernel>', 'exec'), namespace)  # noqa: S102
    kernel = namespace['kernel']
    kernel.source = source
    return kernel


def _recursion(sparse, cos_t, sin_t, qd_t, qdd_t, g):
    """
    Outward and inward passes on component tuples; returns the 6 torques (arrays or floats).

    ``sparse`` holds, per DH row k: (RotX(alpha_k)^T, RotX(alpha_k), -[P_k]x, [P_k]x) and per
    link: (-[Pc]x, [Pc]x, inertia, mass), all as :func:`_sparse` matrices; plus the foot-tip
    row's (cos, sin) of theta_offset_7.
    """
    rows, links, (c7, s7) = sparse
    w, wd, vd = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, g)
    forces, moments = [], []
    for i in range(N_LINKS):  # outward: links 1..6
        c, s = cos_t[i], sin_t[i]
        RtA, _, P, _ = rows[i]
        acc = _add(_cross_const(wd, P), _cross_v(w, _cross_const(w, P)), vd)  # frame i
        vd = _rz_t(c, s, _const_matvec(RtA, acc))
        w_rot = _rz_t(c, s, _const_matvec(RtA, w))
        wd_rot = _rz_t(c, s, _const_matvec(RtA, wd))
        # (R^T w_i) x (qd Z) = qd (w_rot_y, -w_rot_x, 0)
        wd = (wd_rot[0] + w_rot[1] * qd_t[i], wd_rot[1] - w_rot[0] * qd_t[i],
              wd_rot[2] + qdd_t[i])
        w = (w_rot[0], w_rot[1], w_rot[2] + qd_t[i])
        pc, _, inertia, m = links[i]
        vdc = _add(_cross_const(wd, pc), _cross_v(w, _cross_const(w, pc)), vd)
        forces.append(tuple(m * x for x in vdc))
        moments.append(_add(_const_matvec(inertia, wd),
                            _cross_v(w, _const_matvec(inertia, w))))

    f, n = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)  # 7f_7 = 7n_7 = 0
    tau = [0.0] * N_LINKS
    for i in range(N_LINKS - 1, -1, -1):  # inward: links 6..1
        c, s = (c7, s7) if i == N_LINKS - 1 else (cos_t[i + 1], sin_t[i + 1])
        _, RA, _, P_next = rows[i + 1]
        Rf = _const_matvec(RA, _rz(c, s, f))
        Rn = _const_matvec(RA, _rz(c, s, n))
        F = forces[i]
        n = _add(moments[i], Rn, _const_cross(links[i][1], F), _const_cross(P_next, Rf))
        f = _add(Rf, F)
        tau[i] = n[2]
    return tau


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


def mechanical_energy(leg, Q, QD, gravity=None):
    """
    Kinetic and potential energy (N,), (N,) [J] of one leg's links for samples (N, 6).

    Kinetic ``sum 1/2 m |v_c|^2 + 1/2 w . Ic w`` from the outward velocity recursion
    (``v_{i+1} = R^T (v_i + w_i x P_{i+1})``), potential ``sum m g z_c`` with z_c the COM height
    in frame 0 (z up). Used for the power check ``tau . qd = d/dt (T + V)``. At the stand pose
    the COMs hang 0.23, 0.6935, 0.927 and 1.102 m below the hip:
    ``V = -g (12*0.23 + 8*0.6935 + 2*0.927 + 5*1.102) = -153.6898`` J.

    >>> from hubo_description.model import load_model
    >>> kin, pot = mechanical_energy(load_model().leg('right'), [0] * 6, [0] * 6)
    >>> round(float(kin[0]), 9), round(float(pot[0]), 4)
    (0.0, -153.6898)
    """
    dyn = _as_dynamics(leg)
    Q, QD = _as_batch(Q, 'Q'), _as_batch(QD, 'QD')
    g = _default_gravity(gravity)
    n_samples = Q.shape[0]
    R0 = np.broadcast_to(np.eye(3), (n_samples, 3, 3))  # 0R_i
    p0 = np.zeros((n_samples, 3))  # frame i origin in frame 0
    w, v = np.zeros((n_samples, 3)), np.zeros((n_samples, 3))
    kinetic, potential = np.zeros(n_samples), np.zeros(n_samples)
    for i in range(N_LINKS):
        theta = Q[:, i] + dyn.theta_offset[i]
        c, s = np.cos(theta), np.sin(theta)
        Rz = np.zeros((n_samples, 3, 3))
        Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1], Rz[:, 2, 2] = c, -s, s, c, 1.0
        R = dyn.R_alpha[i] @ Rz                              # iR_{i+1}
        v = np.einsum('nji,nj->ni', R, v + np.cross(w, dyn.P[i]))
        w = np.einsum('nji,nj->ni', R, w)
        w[:, 2] += QD[:, i]
        p0 = p0 + R0 @ dyn.P[i]
        R0 = R0 @ R
        vc = v + np.cross(w, dyn.com[i])
        kinetic += 0.5 * dyn.mass[i] * np.einsum('ni,ni->n', vc, vc)
        kinetic += 0.5 * np.einsum('ni,ij,nj->n', w, dyn.inertia[i], w)
        potential += dyn.mass[i] * g * (p0 + R0 @ dyn.com[i])[:, 2]
    return kinetic, potential
