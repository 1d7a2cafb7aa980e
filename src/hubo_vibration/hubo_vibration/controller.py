"""
PD design for a critically damped swing-leg hip loop, in closed form, with its verification.

Control law (per hip axis, plant ``theta'' = -den theta + num u``, see :mod:`.plant`)::

    u = Kff r + Kp (r - theta) - Kd d,      d = s / (tau s + 1) theta      (dirty derivative)

r [rad] is the reference (the commanded hip angle), u [rad] the angle sent to the stiff joint
servo, d [rad/s] the filtered rate of the *measured* angle (tau [s] the filter time constant;
tau = 0 means an ideal rate measurement d = theta_dot). The derivative acts on the measurement,
not on the error, so a step of r gives no derivative kick.

Closed loop (tau > 0)::

    P(s) = tau s^3 + s^2 + (tau (den + num Kp) + num Kd) s + (den + num Kp)

Placing P(s) = tau (s + wc)^2 (s + p) gives, in closed form, an exact real double pole at -wc and
a third real pole at -p with p = 1/tau - 2 wc::

    Kp = (wc^2 (1 - 2 wc tau) - den) / num,     Kd = 2 wc (1 - wc tau)^2 / num

which for tau -> 0 are the ideal PD gains Kp = (wc^2 - den)/num, Kd = 2 wc / num of
P(s) = s^2 + 2 wc s + wc^2 (damping ratio 1). Conditions, checked by :func:`design_pd`:
tau < 1/(2 wc) (else p <= 0: unstable or not real), Kp >= 0, i.e. wc^2 (1 - 2 wc tau) >= den
(the loop may only stiffen the joint; with tau = 0: wc >= w_n = sqrt(den)).

Tracking: theta/r = num (Kff + Kp) (tau s + 1) / P(s), static gain num (Kff + Kp) / (den + num Kp).
* ``feedforward='dynamic'``: the plant's inverse on the reference, u_ff = (r'' + den r) / num,
  plus Kd r' (the derivative of the error, not of theta alone): Kff = den / num, Kv = Kd,
  Ka = 1 / num. Then e = r - theta obeys e'' = -(den + num Kp) e - num Kd e' (tau = 0): the
  loop follows any smooth r exactly once at rest on it; with tau > 0 the rate fed forward is
  unfiltered while the measured one is filtered, an O(tau) mismatch.
* ``feedforward='inverse'``: Kff = den / num (the plant's inverse DC gain), zero
  steady-state error for a constant r, for any reading of the roll numbers.
* ``feedforward='unity'``: Kff = 1, i.e. u = r + Kp (r - theta) - Kd d, the servo's natural
  command. Steady-state error (r - theta)/r = (den - num) / (den + num Kp): 0 for pitch, but for
  the printed roll plant (27.0 / wc^2 ideal) 3.0 % at wc = 30 rad/s.
A ramp r = v t leaves a lag of num Kd v / (den + num Kp) ~ 2 v / wc in both cases (type-0 loop
with the rate fed back on theta only; the numerator zero -1/tau only partly offsets it).

Step response: the zero at -1/tau lies left of the pole at -p, so (tau s + 1)/(tau (s + p)) is a
lag whose impulse response is non-negative; so is that of wc^2 / (s + wc)^2. Their convolution is
non-negative, hence the step response is monotone: zero overshoot. For tau = 0 it is
1 - (1 + wc t) e^{-wc t}, whose 2 % settling time solves (1 + x) e^{-x} = 0.02, x = wc t_s:
x = -1 - W_{-1}(-0.02 / e) = 5.8339 (:func:`settling_time_critical`).

Worked example (the printed roll plant, wc = 30 rad/s, ideal derivative)::

    Kp = (900 - 496.4) / 469.4 = 0.85982,  Kd = 60 / 469.4 = 0.12782,  Kff = 1.05752,
    t_s = 5.8339 / 30 = 0.19446 s.
"""

from dataclasses import dataclass
import math

import numpy as np

FEEDFORWARD_MODES = ('dynamic', 'inverse', 'unity')


class DesignError(ValueError):
    """The requested design would make the loop unstable or a gain negative; message = reason."""


@dataclass(frozen=True)
class PDGains:
    """
    Gains of ``u = Kff r + Kv r' + Ka r'' + Kp (r - theta) - Kd d``.

    kp [rad/rad], kd [s], kff [rad/rad]; kv [s] and ka [s^2] feed the reference's rate and
    acceleration forward (0 but in the 'dynamic' design). ``tau`` [s] is the derivative filter
    time constant, ``wc`` [rad/s] the design frequency (0 for a loop that was not designed,
    e.g. :data:`OPEN_LOOP`).
    """

    kp: float
    kd: float
    kff: float
    tau: float = 0.0
    wc: float = 0.0
    kv: float = 0.0
    ka: float = 0.0

    @property
    def kr(self):
        """Total reference gain Kff + Kp [rad/rad]."""
        return self.kff + self.kp

    def reference_offset(self, rate, acceleration):
        """
        Return the feed-forward of ``rate`` [rad/s], ``acceleration`` [rad/s^2] as a reference.

        (Kv r' + Ka r'') / Kr [rad]: added to r, the loop sees u of the full law (the sampled
        loops take one reference input). Arrays broadcast.
        """
        return (self.kv * np.asarray(rate, float) + self.ka * np.asarray(acceleration, float)
                ) / self.kr


OPEN_LOOP = PDGains(kp=0.0, kd=0.0, kff=1.0)
"""No control: u = r (the uncontrolled, position-commanded joint)."""


# wc^2 (1 - 2 wc tau) against the plant's stiffness: a design at wc = w_n (the least-effort
# critically damped one, Kp = 0) computes to 496.3999999999999 < 496.4 and is no refusal.
STIFFNESS_REL_TOL = 1e-12


def design_pd(plant, wc, tau=0.0, feedforward='inverse'):
    """
    Closed-form PD gains for a critically damped loop (double pole at -wc) on ``plant``.

    ``wc`` [rad/s] closed-loop natural frequency, ``tau`` [s] derivative filter time constant.
    Raises :class:`DesignError` with a reason when the loop would be unstable or a gain negative;
    ``wc`` = w_n (Kp = 0) is accepted within a relative :data:`STIFFNESS_REL_TOL` of the stiffness.

    >>> from hubo_vibration.plant import AxisPlant
    >>> g = design_pd(AxisPlant(num=469.4, den=496.4), wc=30.0)
    >>> round(g.kp, 5), round(g.kd, 5), round(g.kff, 5)
    (0.85982, 0.12782, 1.05752)
    """
    if feedforward not in FEEDFORWARD_MODES:
        raise DesignError(f'feedforward must be one of {FEEDFORWARD_MODES}, got {feedforward!r}')
    if not (math.isfinite(wc) and wc > 0.0):
        raise DesignError(f'closed-loop frequency must be finite and > 0 rad/s, got {wc!r}')
    if not (math.isfinite(tau) and tau >= 0.0):
        raise DesignError(
            f'derivative filter time constant must be finite and >= 0 s, got {tau!r}')
    if tau > 0.0 and 2.0 * wc * tau >= 1.0:
        raise DesignError(
            f'derivative filter too slow: tau = {tau:g} s must be < 1/(2 wc) = {0.5 / wc:g} s '
            'for a stable, real third pole (keep tau well below 1/wc)')
    stiffness = wc * wc * (1.0 - 2.0 * wc * tau)
    if stiffness < plant.den * (1.0 - STIFFNESS_REL_TOL):
        w_min = closed_loop_frequency_min(plant, tau)
        raise DesignError(
            f'closed-loop frequency {wc!r} rad/s too low for a non-negative Kp: the plant is '
            f'already stiffer (w_n = {plant.natural_frequency!r} rad/s); need wc >= '
            f'{w_min!r} rad/s with tau = {tau:g} s (w_n itself is accepted within a relative '
            f'{STIFFNESS_REL_TOL:g}: Kp = 0)')
    kd = 2.0 * wc * (1.0 - wc * tau) ** 2 / plant.num
    dynamic = feedforward == 'dynamic'
    gains = PDGains(kp=max(0.0, (stiffness - plant.den) / plant.num), kd=kd,
                    kff=plant.den / plant.num if feedforward != 'unity' else 1.0,
                    tau=float(tau), wc=float(wc),
                    kv=kd if dynamic else 0.0, ka=1.0 / plant.num if dynamic else 0.0)
    if not np.all(np.real(closed_loop_poles(plant, gains)) < 0.0):
        raise DesignError(f'closed loop not stable with {gains}')  # not reachable by design
    return gains


def closed_loop_frequency_min(plant, tau=0.0):
    """Smallest wc [rad/s] with Kp >= 0: root of wc^2 (1 - 2 wc tau) = den below 1/(3 tau)."""
    if tau <= 0.0:
        return plant.natural_frequency
    if plant.den > 1.0 / (27.0 * tau * tau):  # max of wc^2 (1 - 2 wc tau), at wc = 1/(3 tau)
        return math.inf
    lo, hi = plant.natural_frequency, 1.0 / (3.0 * tau)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mid * mid * (1.0 - 2.0 * mid * tau) < plant.den else (lo, mid)
    return hi


def closed_loop_matrices(plant, gains):
    """
    Continuous closed loop xi' = A xi + B r.

    State xi = [theta, theta_dot, z] (z [rad] the derivative filter's low-pass state, d =
    (theta - z)/tau) when tau > 0, [theta, theta_dot] when tau = 0. Output theta = xi[0].
    """
    n, k, kp, kd = plant.num, plant.den, gains.kp, gains.kd
    if gains.tau > 0.0:
        c = kd / gains.tau
        A = np.array([[0.0, 1.0, 0.0],
                      [-k - n * kp - n * c, 0.0, n * c],
                      [1.0 / gains.tau, 0.0, -1.0 / gains.tau]])
        B = np.array([0.0, n * gains.kr, 0.0])
    else:
        A = np.array([[0.0, 1.0], [-k - n * kp, -n * kd]])
        B = np.array([0.0, n * gains.kr])
    return A, B


def characteristic_polynomial(plant, gains):
    """Coefficients (highest power first) of the closed-loop P(s), monic."""
    n, k, kp, kd, tau = plant.num, plant.den, gains.kp, gains.kd, gains.tau
    if tau > 0.0:
        return np.array([1.0, 1.0 / tau, (k + n * kp) + n * kd / tau, (k + n * kp) / tau])
    return np.array([1.0, n * kd, k + n * kp])


def charpoly_at(A, s):
    """
    det(s I - A) and its s-derivative at ``s``, from the matrix (no eigenvalues).

    The derivative is the sum of the principal (n-1)-minors. A double root at s makes both
    vanish: a well-conditioned check, unlike eigenvalues, which split a double root by
    ~sqrt(machine eps) relative.
    """
    M = s * np.eye(len(A)) - A
    minors = [np.linalg.det(np.delete(np.delete(M, i, 0), i, 1)) for i in range(len(A))]
    return float(np.linalg.det(M)), float(np.sum(minors))


def closed_loop_poles(plant, gains):
    """Closed-loop poles [rad/s] (roots of P(s); a double root is split by ~1e-8 relative)."""
    return np.roots(characteristic_polynomial(plant, gains))


def dominant_damping(poles, wc):
    """(natural frequency [rad/s], damping ratio) of the two poles nearest to -wc."""
    poles = np.asarray(poles)
    pair = poles[np.argsort(np.abs(poles + wc))[:2]]
    wn = math.sqrt(abs(np.real(pair[0] * pair[1])))
    return wn, float(-np.real(pair[0] + pair[1]) / (2.0 * wn))


def settling_time_critical(wc, tol=0.02):
    """
    Settling time [s] (|1 - y| <= tol) of the critically damped step 1 - (1 + wc t) e^{-wc t}.

    Solves (1 + x) e^{-x} = tol with Lambert W, x = -1 - W_{-1}(-tol / e), t_s = x / wc.

    >>> round(settling_time_critical(30.0), 5)
    0.19446
    """
    from scipy.special import lambertw    # 0.6 s to import; the node does not need it
    x = -1.0 - float(np.real(lambertw(-tol / math.e, k=-1)))
    return x / wc


def steady_state_error(plant, gains):
    """Relative static tracking error (r - theta)/r = 1 - num (Kff + Kp) / (den + num Kp)."""
    return 1.0 - plant.num * gains.kr / (plant.den + plant.num * gains.kp)


def step_response(plant, gains, t):
    """
    Closed-form response theta(t) [rad] of the continuous loop to a unit step of r at t = 0.

    Partial fractions of H(s)/s with H = num Kr (s + 1/tau) / ((s + wc)^2 (s + p)) (tau > 0) or
    num Kr / (s + wc)^2 (tau = 0); the loop must come from :func:`design_pd` (double pole at -wc).

    >>> from hubo_vibration.plant import AxisPlant
    >>> g = design_pd(AxisPlant(num=322.3, den=322.3), wc=30.0)
    >>> round(float(step_response(AxisPlant(num=322.3, den=322.3), g, [0.1])[0]), 6)
    0.800852
    """
    t = np.asarray(t, dtype=float)
    w = gains.wc
    if gains.tau <= 0.0:
        K = plant.num * gains.kr
        return K / w ** 2 * (1.0 - (1.0 + w * t) * np.exp(-w * t))
    z = 1.0 / gains.tau
    p = z - 2.0 * w
    K = plant.num * gains.kr

    def f(s):  # (s + wc)^2 H(s) / s
        return K * (s + z) / (s * (s + p))

    a0 = K * z / (w * w * p)                                   # residue at s = 0
    b = K * (z - p) / ((w - p) ** 2 * (-p))                     # residue at s = -p
    d = f(-w)                                                   # (s + wc)^-2 coefficient
    s0 = -w
    c = K * (s0 * (s0 + p) - (s0 + z) * (2.0 * s0 + p)) / (s0 * (s0 + p)) ** 2   # f'(-wc)
    return a0 + b * np.exp(-p * t) + (c + d * t) * np.exp(-w * t)
