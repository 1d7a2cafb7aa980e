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
"""

import math

import numpy as np

from .leg_dynamics import (as_leg_dynamics, DynamicsInputError, gravity_or_default, joint_samples,
                           N_LINKS)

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
