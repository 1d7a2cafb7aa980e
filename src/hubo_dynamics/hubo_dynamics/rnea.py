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

Entry points for one leg: :func:`rnea` (the recursion as written above, with 3x3 matrices),
:func:`rnea_batch` (N samples) and :func:`rnea_fast` (one sample on Python floats); the last two
run the leg's generated straight-line kernel (:mod:`hubo_dynamics.rnea_codegen`). The leg's
constants are a :class:`~hubo_dynamics.leg_dynamics.LegDynamics`; both legs at once:
:mod:`hubo_dynamics.robot`; kinetic and potential energy: :mod:`hubo_dynamics.energy`.

Beyond the report (issue 15): :func:`rnea_general`, the same recursion with a base that translates
(``0vdot_0`` any vector, gravity included) and a load on the foot (``7f_7``, ``7n_7``), which also
returns the wrench at the base, the foot tip's motion and the leg's COM; it runs a second traced
kernel per leg (:func:`general_kernel`) and serves :mod:`hubo_dynamics.balance`.
"""

from dataclasses import dataclass
import functools
import math

import numpy as np

from .leg_dynamics import (as_leg_dynamics, DynamicsInputError, gravity_or_default, joint_samples,
                           N_LINKS)
# The building blocks of the leg's generated kernel, shared by the generalised recursion.
from .rnea_codegen import (_add, _const_matvec, _cross_v, _inline_single_use, _rz, _rz_t,
                           _Sym)

BATCH_CHUNK = 4096  # samples per pass of rnea_batch: (N,) work arrays of 32 kB stay in cache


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
    dyn = as_leg_dynamics(leg)
    q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
    g = gravity_or_default(gravity)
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
    dyn = as_leg_dynamics(leg)
    Q, QD, QDD = (joint_samples(x, name) for x, name in ((Q, 'Q'), (QD, 'QD'), (QDD, 'QDD')))
    if not Q.shape == QD.shape == QDD.shape:
        raise DynamicsInputError(f'Q, QD, QDD shapes differ: {Q.shape} {QD.shape} {QDD.shape}')
    g = gravity_or_default(gravity)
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
    dyn = as_leg_dynamics(leg)
    theta = [float(t) for t in np.add(dyn.theta_offset[:N_LINKS], q)]
    if len(theta) != N_LINKS or len(qd) != N_LINKS or len(qdd) != N_LINKS:
        raise DynamicsInputError('q, qd, qdd must have 6 values each')
    tau = dyn.kernel(*[math.cos(t) for t in theta], *[math.sin(t) for t in theta],
                     *[float(x) for x in qd], *[float(x) for x in qdd],
                     gravity_or_default(gravity))
    return np.array(tau, dtype=float)


# The generalised recursion (moving base, loaded foot) -----------------------------------------
GENERAL_OUTPUTS = (('torques', N_LINKS), ('base_force', 3), ('base_moment', 3),
                   ('sole_position', 3), ('sole_velocity', 3), ('sole_acceleration', 3),
                   ('com', 3))


@dataclass(frozen=True)
class LegWrench:
    """
    Result of :func:`rnea_general` for N samples of one leg, every vector in dh_base [SI].

    ``torques`` (N, 6) [N m], DH order. ``base_force``, ``base_moment`` (N, 3) [N, N m]: the
    wrench the base exerts on link 1, moment about the dh_base origin (Craig's ``0f_1`` and
    ``0n_1 + 0P_1 x 0f_1``). ``sole_position`` (N, 3) [m], ``sole_velocity`` (N, 3) [m/s],
    ``sole_acceleration`` (N, 3) [m/s^2]: the foot tip (frame 7) relative to the base (the time
    derivatives of its dh_base coordinates; the classical acceleration). ``com`` (N, 3) [m]:
    the leg's centre of mass; ``mass`` [kg]: the leg's.
    """

    torques: np.ndarray
    base_force: np.ndarray
    base_moment: np.ndarray
    sole_position: np.ndarray
    sole_velocity: np.ndarray
    sole_acceleration: np.ndarray
    com: np.ndarray
    mass: float


def _scale(k, v):
    return tuple(k * x for x in v)


def _sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def _to_next(R_alpha_T, c, s, v):
    """``kR_{k+1}^T v``: frame k -> frame k+1 (RotZ(theta)^T RotX(alpha)^T)."""
    return _rz_t(c, s, _const_matvec(R_alpha_T, v))


def _to_previous(R_alpha, c, s, v):
    """``kR_{k+1} v``: frame k+1 -> frame k (RotX(alpha) RotZ(theta))."""
    return _const_matvec(R_alpha, _rz(c, s, v))


def general_constants(dyn):
    """
    Hashable constants of :func:`general_recursion` for a :class:`LegDynamics`.

    ``(dyn.sparse, P, com, mass)``: the sparse matrices of the generated kernel
    (:func:`~hubo_dynamics.rnea_codegen.sparse_constants`) and the vectors ``P`` (7 x 3) [m],
    ``com`` (6 x 3) [m] and the masses (6,) [kg] as tuples of floats.
    """
    def as_tuples(a):
        return tuple(tuple(float(x) for x in row) for row in np.asarray(a, dtype=float))
    return dyn.sparse, as_tuples(dyn.P), as_tuples(dyn.com), tuple(float(m) for m in dyn.mass)


def general_recursion(constants, cos_t, sin_t, qd_t, qdd_t, base, foot=None):
    """
    Run the recursion of :func:`rnea_general` on component tuples (arrays, floats or traced).

    ``constants``: :func:`general_constants`; ``cos_t``, ``sin_t``, ``qd_t``, ``qdd_t``: 6 values
    each (cos and sin of theta_1..6); ``base``: 3 values of ``0vdot_0`` (dh_base, gravity
    included); ``foot``: None or (force, moment), 3 values each, the load on the foot tip in
    dh_base. Returns the flat tuple of :data:`GENERAL_OUTPUTS` (6 torques, then 3 values each).
    The outward pass also carries the base's velocity (zero: the velocities are relative to
    the base) and the load, rotated into frame 7.
    """
    (rows, links, (c7, s7)), P, com, mass = constants
    zero = (0.0, 0.0, 0.0)
    w, wd, v, vd = zero, zero, zero, tuple(base)
    load = None if foot is None else tuple(tuple(x) for x in foot)
    forces, moments = [], []
    for k in range(N_LINKS + 1):            # frame k -> k+1; k = 6: the fixed foot tip
        c, s = (c7, s7) if k == N_LINKS else (cos_t[k], sin_t[k])
        R_alpha_T, _, minus_P_cross, _ = rows[k]
        wP = _const_matvec(minus_P_cross, w)        # w x P
        vd = _to_next(R_alpha_T, c, s, _add(_const_matvec(minus_P_cross, wd), _cross_v(w, wP),
                                            vd))
        v = _to_next(R_alpha_T, c, s, _add(v, wP))   # v_{k+1} = R^T (v_k + w_k x P)
        if load is not None:
            load = tuple(_to_next(R_alpha_T, c, s, x) for x in load)
        if k == N_LINKS:
            break
        w_rot = _to_next(R_alpha_T, c, s, w)
        wd_rot = _to_next(R_alpha_T, c, s, wd)
        wd = (wd_rot[0] + w_rot[1] * qd_t[k], wd_rot[1] - w_rot[0] * qd_t[k],
              wd_rot[2] + qdd_t[k])
        w = (w_rot[0], w_rot[1], w_rot[2] + qd_t[k])
        minus_pc_cross, _, inertia, m = links[k]
        vdc = _add(_const_matvec(minus_pc_cross, wd),
                   _cross_v(w, _const_matvec(minus_pc_cross, w)), vd)
        forces.append(_scale(m, vdc))
        moments.append(_add(_const_matvec(inertia, wd), _cross_v(w, _const_matvec(inertia, w))))

    # 7f_7, 7n_7: what the foot exerts on the environment, minus the load on it.
    f, n = (zero, zero) if load is None else (_scale(-1.0, load[0]), _scale(-1.0, load[1]))
    sole, first_moment, mass_below = zero, zero, 0.0   # first_moment = sum m_k c_k, frame i
    tau = [0.0] * N_LINKS
    for i in range(N_LINKS - 1, -1, -1):    # link i+1: from frame i+2 into frame i+1
        c, s = (c7, s7) if i == N_LINKS - 1 else (cos_t[i + 1], sin_t[i + 1])
        _, R_alpha, _, P_cross = rows[i + 1]
        Rf, Rn, v, vd = (_to_previous(R_alpha, c, s, x) for x in (f, n, v, vd))
        sole = _add(_to_previous(R_alpha, c, s, sole), P[i + 1])
        first_moment = _add(_scale(mass[i], com[i]), _to_previous(R_alpha, c, s, first_moment),
                            _scale(mass_below, P[i + 1]))
        mass_below += mass[i]
        F = forces[i]
        n = _add(moments[i], Rn, _const_matvec(links[i][1], F), _const_matvec(P_cross, Rf))
        f = _add(Rf, F)
        tau[i] = n[2]
    _, R_alpha, _, P_cross = rows[0]
    f0, n0, v0, a0, s0, g0 = (_to_previous(R_alpha, cos_t[0], sin_t[0], x)
                              for x in (f, n, v, vd, sole, first_moment))
    return (*tau, *f0, *_add(n0, _const_matvec(P_cross, f0)), *_add(s0, P[0]), *v0,
            *_sub(a0, base), *_scale(1.0 / mass_below, _add(g0, _scale(mass_below, P[0]))))


@functools.lru_cache(maxsize=16)
def general_kernel(constants, loaded):
    """
    Straight-line function of :func:`general_recursion` (traced like the leg's kernel).

    Signature ``kernel(c1..c6, s1..s6, qd1..qd6, qdd1..qdd6, bx, by, bz[, fx, fy, fz, mx, my,
    mz]) -> the 24 values of GENERAL_OUTPUTS`` (the load arguments when ``loaded``), on floats
    or (N,) arrays alike; cached per leg (``constants``: :func:`general_constants`).
    """
    lines = []
    names = [f'{kind}{i + 1}' for kind in ('c', 's', 'qd', 'qdd') for i in range(N_LINKS)]
    names += ['bx', 'by', 'bz'] + (['fx', 'fy', 'fz', 'mx', 'my', 'mz'] if loaded else [])
    syms = [_Sym(name, lines) for name in names]
    k = N_LINKS
    foot = (syms[4 * k + 3:4 * k + 6], syms[4 * k + 6:4 * k + 9]) if loaded else None
    out = general_recursion(constants, syms[:k], syms[k:2 * k], syms[2 * k:3 * k],
                            syms[3 * k:4 * k], syms[4 * k:4 * k + 3], foot)
    returned = [_Sym.ref(x) for x in out]
    source = '\n'.join([f'def kernel({", ".join(names)}):', *_inline_single_use(lines, returned),
                        f'    return ({", ".join(returned)},)', ''])
    namespace = {}
    exec(compile(source, '<hubo_dynamics.rnea general kernel>', 'exec'), namespace)  # noqa: S102
    kernel = namespace['kernel']
    kernel.source = source
    return kernel


def _vector_samples(x, n, name):
    """Return ``x`` (3,) as 3 floats, or (N, 3) as 3 arrays (N,) (dh_base components)."""
    x = np.asarray(x, dtype=float)
    if x.shape not in ((3,), (n, 3)) or not np.all(np.isfinite(x)):
        raise DynamicsInputError(f'{name} must be (3,) or ({n}, 3) finite values, got {x.shape}')
    return tuple(float(c) for c in x) if x.ndim == 1 else tuple(np.ascontiguousarray(x.T))


def rnea_general(leg, Q, QD, QDD, base_acceleration, foot_force=None, foot_moment=None):
    """
    One leg's Newton-Euler recursion with a translating base and a load on the foot.

    The generalisation of :func:`rnea` (same recursion, frames and units) to a base (frame 0 =
    dh_base) that translates without rotating (``w_0 = wd_0 = 0``) and to a loaded foot:
    ``0vdot_0 = base_acceleration`` (3,) or (N, 3) [m/s^2] in dh_base, gravity included (the
    base's linear acceleration plus ``g z``; :func:`rnea` is ``(0, 0, g)``); ``foot_force``
    [N] and ``foot_moment`` [N m] (3,) or (N, 3): the wrench the environment exerts on the foot,
    moment about the foot tip (frame 7 origin), dh_base axes (None: no load), so that Craig's
    ``7f_7 = -7R_0 foot_force`` and ``7n_7 = -7R_0 foot_moment``. ``Q``, ``QD``, ``QDD``: (N, 6)
    or (6,) [rad, rad/s, rad/s^2], DH order. With a load, ``torques = rnea - J^T (force,
    moment)``, J the foot tip's geometric Jacobian in dh_base.

    The outward pass also gives the foot tip's velocity and classical acceleration relative to
    the base, and an inward pass of positions the foot tip and the leg's centre of mass.
    Vectorised over the N samples (the leg's straight-line :func:`general_kernel`); returns a
    :class:`LegWrench`.

    Worked example: the hanging straight right leg (q = 0, 34 kg) accelerated upward at 1 m/s^2
    on top of gravity needs ``34 * 10.80665 = 367.4261`` N from the base. A 100 N push along
    dh_base x on its foot tip, 1.277 m below the hip roll axis and 0.35 m below the ankle roll
    axis (both along -y), has the moments ``1.277 * 100`` and ``0.35 * 100`` N m about those
    axes, which the joints hold with ``-J^T f``: -127.7 and -35 N m; the base holds -100 N.

    >>> from hubo_description.model import load_model
    >>> out = rnea_general(load_model().leg('right'), [0] * 6, [0] * 6, [0] * 6, [0, 0, 10.80665],
    ...                    foot_force=[100.0, 0.0, 0.0])
    >>> np.round(out.base_force[0], 4).tolist(), np.round(out.torques[0], 6).tolist()
    ([-100.0, 0.0, 367.4261], [0.0, -127.7, 0.0, 0.0, 0.0, -35.0])
    """
    dyn = as_leg_dynamics(leg)
    Q, QD, QDD = (joint_samples(x, name) for x, name in ((Q, 'Q'), (QD, 'QD'), (QDD, 'QDD')))
    if not Q.shape == QD.shape == QDD.shape:
        raise DynamicsInputError(f'Q, QD, QDD shapes differ: {Q.shape} {QD.shape} {QDD.shape}')
    n = Q.shape[0]
    loaded = foot_force is not None or foot_moment is not None
    vectors = [base_acceleration] + ([np.zeros(3) if foot_force is None else foot_force,
                                      np.zeros(3) if foot_moment is None else foot_moment]
                                     if loaded else [])
    names = ('base_acceleration', 'foot_force', 'foot_moment')
    vectors = [np.asarray(x, dtype=float) for x in vectors]
    for x, name in zip(vectors, names):
        _vector_samples(x, n, name)                   # shape and finiteness
    kernel = general_kernel(general_constants(dyn), loaded)
    out = np.empty((n, sum(size for _, size in GENERAL_OUTPUTS)))
    for start in range(0, n, BATCH_CHUNK):            # chunks keep the arrays in cache
        rows = slice(start, start + BATCH_CHUNK)
        theta = Q[rows].T + dyn.theta_offset[:N_LINKS, None]
        extra = [c for x in vectors
                 for c in (_vector_samples(x, n, '') if x.ndim == 1 else x[rows].T)]
        values = kernel(*np.cos(theta), *np.sin(theta), *np.ascontiguousarray(QD[rows].T),
                        *np.ascontiguousarray(QDD[rows].T), *extra)
        out[rows] = np.stack(np.broadcast_arrays(*values, theta[0]), axis=1)[:, :-1]
    fields, start = {}, 0
    for name, size in GENERAL_OUTPUTS:
        fields[name] = out[:, start:start + size]
        start += size
    return LegWrench(mass=float(np.sum(dyn.mass)), **fields)
