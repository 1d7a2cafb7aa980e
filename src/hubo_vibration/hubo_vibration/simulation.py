"""
Sampled-data simulation of the hip vibration plant with the digital PD loop, fixed step.

Discretisation: the plant is continuous and driven by the controller's output u held constant
over each step (zero-order hold, what a digital servo does), so its exact discrete model is
x_{k+1} = Ad x_k + Bd u_k with [[Ad, Bd], [0, I]] = expm([[A, B], [0, 0]] dt) (Van Loan). This is
what ``scipy.signal.cont2discrete(method='zoh')`` computes too (a test checks they agree); calling
``scipy.linalg.expm`` directly keeps the core to one small, explicit formula without the
``scipy.signal`` system objects. The result is exact for any dt: no integration error, stable for
an undamped plant (an explicit integrator would pump energy into the 3.5 Hz mode).

Controller (digital, at the same step): it samples theta_k and filters the rate with the dirty
derivative of :mod:`.controller`, d = (theta - z)/tau with z' = (theta - z)/tau, integrated
exactly over each step for theta linear between its samples (first-order hold; causal, since
z_k is computed once theta_k is measured): z_k+1 = a z_k + (1 - a) theta_k + beta (theta_k+1 -
theta_k), a = exp(-dt/tau), beta = 1 - tau (1 - a)/dt. Unlike a ZOH of theta, this passes a ramp
with unit gain (a ZOH of the filter input overstates the rate by dt/(2 tau), 25 % at 1 kHz with
tau = 2 ms). Then u_k = Kr r_k - Kp theta_k - Kd d_k, held over the step. theta_k+1 is linear
in the loop state, so the whole loop is one linear recurrence xi_k+1 = Phi xi_k + Gamma r_k with
xi = [theta, theta_dot, z] (:class:`SampledLoop`). The design is continuous-time; the sampled
loop converges to it as dt -> 0 with error O(dt) (the hold of u): for a unit step of r about
5e-3 at 1 kHz, 5e-5 at 100 kHz, and it keeps zero overshoot (test_simulation).

Vectorisation: a run of N steps is Phi^k xi_0 plus a convolution of the impulse response
h_m = Phi^m Gamma with r; the powers Phi^0..Phi^N come from log2(N) batched matrix products
(:func:`matrix_powers`), the convolution from an FFT. The real-time engine
(:class:`VibrationEngine`) advances several loops at once and a batch of n steps per call from
precomputed powers, so the node never loops in Python per step.
"""

import math

import numpy as np
import scipy.linalg

from .controller import OPEN_LOOP
from .plant import AXES

ROWS = ('closed_roll', 'closed_pitch', 'open_roll', 'open_pitch')
"""Loops of :class:`VibrationEngine`, in state-array order."""
MAX_DISTURBANCE = {'angle': 0.5, 'impulse': 20.0}
"""Largest accepted disturbance: angle [rad], impulse [rad/s] (a small-motion linear model)."""
THETA, OMEGA, FILTER = 0, 1, 2
"""Indices of the loop state xi = [theta [rad], theta_dot [rad/s], z [rad]]."""


def zoh_discretize(A, B, dt):
    """
    Exact zero-order-hold discretisation (Ad, Bd) of x' = A x + B u over ``dt`` [s].

    >>> Ad, Bd = zoh_discretize(np.array([[0.0]]), np.array([[2.0]]), 0.5)
    >>> float(Ad[0, 0]), float(Bd[0, 0])
    (1.0, 1.0)
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.asarray(B, dtype=float).reshape(len(A), -1)
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A, B
    E = scipy.linalg.expm(M * dt)
    return E[:n, :n], E[:n, n:]


class SampledLoop:
    """
    Discrete loop xi_{k+1} = phi xi_k + gamma r_k of one axis (plant + digital PD), step dt [s].

    ``gains`` = :data:`~hubo_vibration.controller.OPEN_LOOP` gives the uncontrolled plant
    (u = r); the filter state then runs along unused. With tau = 0 the controller reads the
    plant rate directly (an ideal rate sensor).
    """

    def __init__(self, plant, gains, dt):
        """Build phi (3, 3) and gamma (3,) for ``plant`` (AxisPlant), ``gains`` (PDGains)."""
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f'time step must be finite and > 0 s, got {dt!r}')
        self.plant, self.gains, self.dt = plant, gains, float(dt)
        A, B = plant.state_space()
        Ad, Bd = zoh_discretize(A, B, dt)
        if gains.tau > 0.0:
            a = math.exp(-dt / gains.tau)
            beta = 1.0 + gains.tau * math.expm1(-dt / gains.tau) / dt   # FOH weight
            d_row = np.array([1.0, 0.0, -1.0]) / gains.tau
        else:
            a, beta = 0.0, 1.0                           # z just follows theta (unused)
            d_row = np.array([0.0, 1.0, 0.0])
        K = gains.kp * np.array([1.0, 0.0, 0.0]) + gains.kd * d_row   # u = Kr r - K xi
        phi = np.zeros((3, 3))
        phi[:2, :2] = Ad
        bu = np.array([Bd[0, 0], Bd[1, 0], 0.0])
        phi -= np.outer(bu, K)
        gamma = bu * gains.kr
        # Filter row (first-order hold of theta, see the module docstring), using
        # theta_k+1 = phi[0] xi_k + gamma[0] r_k from the plant row just built.
        phi[2] = np.array([1.0 - a - beta, 0.0, a]) + beta * phi[0]
        gamma[2] = beta * gamma[0]
        self.phi, self.gamma = phi, gamma

    @property
    def spectral_radius(self):
        """Largest |eigenvalue| of phi (< 1: asymptotically stable)."""
        return float(np.max(np.abs(np.linalg.eigvals(self.phi))))

    def equilibrium(self, r):
        """Rest state xi for a constant reference ``r`` [rad] (theta = z, theta_dot = 0)."""
        p, g = self.plant, self.gains
        theta = p.num * g.kr * r / (p.den + p.num * g.kp)
        return np.array([theta, 0.0, theta])


def sampled_step(phi, gamma, state, r):
    """One step of stacked loops: state (L, 3), phi (L, 3, 3), gamma (L, 3), r (L,) [rad]."""
    return np.einsum('lij,lj->li', phi, state) + gamma * np.asarray(r)[:, None]


def matrix_powers(phi, n):
    """Powers phi^0 .. phi^n, shape (n + 1, ..., 3, 3), by repeated doubling (log2 n products)."""
    eye = np.broadcast_to(np.eye(phi.shape[-1]), phi.shape)
    powers = eye[None].copy()
    top = phi.copy()                      # phi^len(powers)
    while len(powers) <= n:
        powers = np.concatenate([powers, powers @ top[None]])
        top = top @ top
    return powers[:n + 1]


def simulate(loop, xi0, r):
    """
    States xi_0 .. xi_N (N + 1, 3) of ``loop`` driven by the reference samples ``r`` (N,).

    Vectorised: xi_k = phi^k xi_0 + sum_j phi^(k-1-j) gamma r_j via powers and FFT convolution.
    """
    r = np.asarray(r, dtype=float)
    n = len(r)
    powers = matrix_powers(loop.phi, n)
    states = powers @ np.asarray(xi0, dtype=float)
    if n and np.any(r):
        # Imported here: scipy.signal takes 2.5 s to import, and the node never simulates.
        from scipy.signal import fftconvolve
        h = powers[:n] @ loop.gamma                                      # (N, 3)
        forced = fftconvolve(h, r[:, None], axes=0)[:n]    # sum_j h_{k-j} r_j
        states[1:] += forced
    return states


class VibrationEngine:
    """
    Real-time engine: the closed and the open loop of both hip axes, stepped at a fixed dt.

    It never reads a clock: :meth:`step` advances one period, :meth:`advance` n periods (one
    batched product), :meth:`update` the periods due in ``elapsed`` seconds. State ``xi`` (4, 3),
    rows :data:`ROWS`. References ``r`` are (roll, pitch) commanded hip angles [rad].
    """

    def __init__(self, plants, gains, dt, control_enabled=True, max_batch=256):
        """``plants``/``gains``: dicts axis -> AxisPlant / PDGains; ``dt`` [s] loop period."""
        self.max_batch = int(max_batch)
        self.xi = np.zeros((4, 3))
        self._pending = 0.0
        self.steps = 0
        self.configure(plants, gains, dt, control_enabled)

    def configure(self, plants, gains, dt, control_enabled=True):
        """(Re)build the discrete loops, keeping the state (bumpless re-design)."""
        closed = [SampledLoop(plants[a], gains[a] if control_enabled else OPEN_LOOP, dt)
                  for a in AXES]
        loops = closed + [SampledLoop(plants[a], OPEN_LOOP, dt) for a in AXES]
        self.loops, self.dt, self.control_enabled = loops, float(dt), bool(control_enabled)
        self.phi = np.stack([lp.phi for lp in loops])
        self.gamma = np.stack([lp.gamma for lp in loops])
        self._powers = matrix_powers(self.phi, self.max_batch)  # (B + 1, 4, 3, 3)
        self._sums = np.cumsum(np.einsum('klij,lj->kli', self._powers[:-1], self.gamma), axis=0)

    def reset(self, r=(0.0, 0.0)):
        """Put every loop at rest at the reference ``r`` (roll, pitch) [rad]."""
        r4 = np.tile(np.asarray(r, dtype=float), 2)
        self.xi = np.stack([lp.equilibrium(ri) for lp, ri in zip(self.loops, r4)])

    def inject(self, axis, kind, magnitude):
        """
        Disturb closed and open loop alike: axis 'roll'|'pitch'|'' (both).

        'angle' adds ``magnitude`` [rad] to theta and to the filter state z, i.e. the leg starts
        displaced at rest (the low-pass of a resting angle equals it; an angle cannot jump, so no
        derivative kick). 'impulse' adds ``magnitude`` [rad/s] to theta_dot. Raises ValueError
        for a bad axis or kind, or a magnitude beyond :data:`MAX_DISTURBANCE`.
        """
        if axis not in ('roll', 'pitch', ''):
            raise ValueError(f"axis must be 'roll', 'pitch' or '' (both), got {axis!r}")
        if kind not in ('angle', 'impulse'):
            raise ValueError(f"kind must be 'angle' [rad] or 'impulse' [rad/s], got {kind!r}")
        limit = MAX_DISTURBANCE[kind]
        if not (math.isfinite(magnitude) and abs(magnitude) <= limit):
            raise ValueError(f'{kind} magnitude must be finite and within +-{limit:g} '
                             f'({"rad" if kind == "angle" else "rad/s"}), got {magnitude!r}')
        cols = [THETA, FILTER] if kind == 'angle' else [OMEGA]
        for i, name in enumerate(ROWS):
            if axis in ('', name.split('_')[1]):
                self.xi[i, cols] += magnitude

    def _references(self, r, rate, acceleration):
        # The closed loops take the feed-forward of the reference's rate and acceleration as a
        # reference offset (PDGains.reference_offset); the open loops take r as it is.
        r = np.asarray(r, dtype=float)
        closed = [r[k] + lp.gains.reference_offset(rate[k], acceleration[k])
                  for k, lp in enumerate(self.loops[:len(AXES)])]
        return np.concatenate([closed, r])

    def step(self, r, rate=(0.0, 0.0), acceleration=(0.0, 0.0)):
        """
        Advance one period with reference ``r`` (roll, pitch) [rad]; return the state (4, 3).

        ``rate`` [rad/s], ``acceleration`` [rad/s^2]: the reference's, for a design that feeds
        them forward ('dynamic'; the others ignore them).
        """
        self.xi = sampled_step(self.phi, self.gamma, self.xi,
                               self._references(r, rate, acceleration))
        self.steps += 1
        return self.xi

    def advance(self, n, r, rate=(0.0, 0.0), acceleration=(0.0, 0.0)):
        """Advance ``n`` periods at constant references; return the states after each (n, 4, 3)."""
        if n == 1:
            return self.step(r, rate, acceleration).copy()[None]
        r4 = self._references(r, rate, acceleration)
        out = []
        while n > 0:
            m = min(n, self.max_batch)
            block = (np.einsum('klij,lj->kli', self._powers[1:m + 1], self.xi)
                     + self._sums[:m] * r4[None, :, None])
            out.append(block)
            self.xi = block[-1].copy()
            self.steps += m
            n -= m
        return np.concatenate(out) if out else np.zeros((0, 4, 3))

    def update(self, elapsed, r, rate=(0.0, 0.0), acceleration=(0.0, 0.0)):
        """Advance by the periods due in ``elapsed`` [s] (remainder kept); return (n, 4, 3)."""
        self._pending += float(elapsed)
        n = int(math.floor(self._pending / self.dt + 1e-9))
        self._pending -= n * self.dt
        return self.advance(n, r, rate, acceleration)


def disturbance_responses(plants, gains, dt, duration, angle=0.0, impulse=0.0):
    """
    Responses to an initial hip disturbance, with and without PD (report Fig. 17).

    Returns (t [s] (N+1,), {axis: (theta_closed, theta_open)} [rad] each (N+1,)), the loops at
    rest at r = 0 then displaced by ``angle`` [rad] and/or kicked by ``impulse`` [rad/s].
    """
    n = int(round(duration / dt))
    t = np.arange(n + 1) * dt
    out = {}
    for axis in AXES:
        res = []
        for g in (gains[axis], OPEN_LOOP):
            loop = SampledLoop(plants[axis], g, dt)
            res.append(simulate(loop, [angle, impulse, angle], np.zeros(n))[:, THETA])
        out[axis] = tuple(res)
    return t, out
