"""
Kinetic and potential energy of one HUBO FX-1 leg's links: the power check of the torques.

Pure numpy, no ROS. A separate path from the Newton-Euler recursion of :mod:`hubo_dynamics.rnea`
(velocities only, no forces), over the same constants (:class:`LegDynamics`) and frames, so that
``tau . qd = d/dt (T + V)`` checks the torques. Units: q [rad], qd [rad/s], gravity [m/s^2],
energies [J].
"""

import numpy as np

from .leg_dynamics import as_leg_dynamics, gravity_or_default, joint_samples, N_LINKS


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
    dyn = as_leg_dynamics(leg)
    Q, QD = joint_samples(Q, 'Q'), joint_samples(QD, 'QD')
    g = gravity_or_default(gravity)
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
