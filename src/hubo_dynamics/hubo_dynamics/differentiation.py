"""
Causal filtered finite differences: accelerations of a bare /joint_states stream.

Pure numpy, no ROS, no clock: the caller passes each sample's stamp [s].

Scheme (per joint, stamps t_k, any spacing):

* velocity v_k: the sample's velocity when it carries one, else the backward difference of
  positions ``(q_k - q_{k-1}) / dt_k``;
* raw acceleration ``u_k = (v_k - v_{k-1}) / dt_k`` (backward difference, half a sample of lag);
* first-order low-pass of time constant ``tau_f`` [s], exact for irregular steps:
  ``a_k = a_{k-1} + beta_k (u_k - a_{k-1})`` with ``beta_k = 1 - exp(-dt_k / tau_f)``
  (``tau_f = 0``: no filtering). The filter starts at the first raw value (no start-up transient).

Steady state on a sinusoid of angular frequency w at a fixed step h: the estimate is the true
acceleration times ``(1 - e^{-jwh}) / (jwh) * beta / (1 - (1 - beta) e^{-jwh})`` (a lag of about
``h/2 + tau_f``, a gain near 1 for ``w tau_f << 1``); :func:`steady_state_gain` gives it.

A non-increasing stamp is ignored (the previous estimate is kept); a gap longer than
``max_gap`` [s] restarts the estimator.
"""

import math

import numpy as np


class FilteredDifferentiator:
    """
    Stepped estimator of joint accelerations [rad/s^2] from (stamp, position, velocity).

    >>> diff = FilteredDifferentiator(n_joints=1, time_constant=0.0)
    >>> for t in (0.0, 0.01, 0.03):
    ...     qd, qdd, ready = diff.update(t, [0.5 * 2.0 * t * t], [2.0 * t])
    >>> float(qdd[0]), ready
    (2.0, True)
    """

    def __init__(self, n_joints, time_constant, max_gap=0.5):
        """Estimate ``n_joints`` joints; low-pass ``time_constant``, restart ``max_gap`` [s]."""
        if time_constant < 0.0 or not np.isfinite(time_constant):
            raise ValueError(f'time_constant must be finite and >= 0, got {time_constant}')
        if max_gap <= 0.0:
            raise ValueError(f'max_gap must be > 0, got {max_gap}')
        self.n_joints = int(n_joints)
        self.time_constant = float(time_constant)
        self.max_gap = float(max_gap)
        self.reset()

    def reset(self):
        """Forget the history: the next sample starts a new estimate."""
        self._t = None
        self._q = None
        self._v = None
        self._a = None

    def update(self, t, q, qd=None):
        """
        Feed one sample; return (velocity (n,), acceleration (n,), ready).

        ``t`` [s], ``q`` (n,) [rad], ``qd`` (n,) [rad/s] or None (estimated from positions).
        ``ready`` is False while the history is too short (the acceleration is then 0, and the
        velocity too when neither given nor estimable) or when the stamp did not increase.
        """
        q = np.asarray(q, dtype=float)
        zeros = np.zeros(self.n_joints)
        if self._t is not None:
            dt = float(t) - self._t
            if dt <= 0.0:
                v = self._v if self._v is not None else zeros
                return v, (self._a if self._a is not None else zeros), False
            if dt > self.max_gap:
                self.reset()
        if self._t is None:
            self._t, self._q = float(t), q
            self._v = None if qd is None else np.asarray(qd, dtype=float)
            return (zeros if self._v is None else self._v), zeros, False
        v = (q - self._q) / dt if qd is None else np.asarray(qd, dtype=float)
        v_prev = self._v
        self._t, self._q, self._v = float(t), q, v
        if v_prev is None:
            return v, zeros, False
        raw = (v - v_prev) / dt
        if self._a is None or self.time_constant == 0.0:
            self._a = raw
        else:
            self._a = self._a + (1.0 - math.exp(-dt / self.time_constant)) * (raw - self._a)
        return v, self._a, True


def differentiate(t, q, qd=None, time_constant=0.0, max_gap=0.5):
    """
    Offline run of :class:`FilteredDifferentiator` over a recorded stream.

    ``t`` (N,) [s], ``q`` (N, n) [rad], ``qd`` (N, n) [rad/s] or None. Returns the velocity and
    acceleration estimates (N, n) and the ready flags (N,).
    """
    q = np.asarray(q, dtype=float)
    q = q[:, None] if q.ndim == 1 else q
    if qd is not None:
        qd = np.asarray(qd, dtype=float).reshape(q.shape)
    diff = FilteredDifferentiator(q.shape[1], time_constant, max_gap)
    vel, acc, ready = np.zeros_like(q), np.zeros_like(q), np.zeros(len(q), dtype=bool)
    for k, tk in enumerate(np.asarray(t, dtype=float)):
        vel[k], acc[k], ready[k] = diff.update(tk, q[k], None if qd is None else qd[k])
    return vel, acc, ready


def steady_state_gain(omega, step, time_constant):
    """
    Complex gain of estimate / true acceleration on a sinusoid (velocity input, fixed step).

    ``omega`` [rad/s], ``step`` h [s], ``time_constant`` [s].

    >>> g = steady_state_gain(2 * np.pi, 0.001, 0.0)
    >>> round(float(abs(g)), 6), round(float(-np.angle(g) / (2 * np.pi)), 6)  # lag [s] = h/2
    (0.999998, 0.0005)
    """
    z_inv = np.exp(-1j * omega * step)
    beta = 1.0 if time_constant == 0.0 else 1.0 - np.exp(-step / time_constant)
    return (1.0 - z_inv) / (1j * omega * step) * beta / (1.0 - (1.0 - beta) * z_inv)
