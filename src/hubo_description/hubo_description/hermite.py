"""
Joint-space interpolation in the probabilists' Hermite basis (report section D).

The report writes a joint trajectory as ``theta(t) = sum_k a_k H_k(x)`` with the probabilists'
Hermite polynomials ``H_0 = 1, H_1 = x, H_2 = x^2 - 1, H_3 = x^3 - 3x`` (and, for the optional
quintic, ``H_4 = x^4 - 6x^2 + 3, H_5 = x^5 - 10x^3 + 15x``). The report writes ``H_k(t)``, with
time itself as the argument; here it is the **normalised time** ``x = t / t_f`` in [0, 1], ``t``
[s] measured from the start of the segment and ``t_f`` [s] its duration. Both span the cubics of
a segment, so the trajectory is the same; only the coefficients ``a_k`` differ (and are better
conditioned for segments of any length). The coefficients ``a_k`` solve the boundary conditions

* cubic (the report's, default): theta(0) = theta_0, theta(t_f) = theta_f and the end velocities
  (zero in the report: ``theta'(0) = theta'(t_f) = 0``);
* quintic (optional, smoother torques): the same plus the end accelerations (zero by default).

With zero end velocities the cubic equals the textbook blend
``theta_0 + (theta_f - theta_0) (3 s^2 - 2 s^3)``, ``s = t / t_f``.

Outside [0, t_f] a segment **holds**: before the start it returns theta_0, after the end
theta_f, both with zero velocity and acceleration (also when the end velocities are not zero:
a segment never extrapolates).

Units: angles [rad], velocities [rad/s], accelerations [rad/s^2], times [s]. Everything is
vectorised: ``n`` time samples by ``J`` joints.

A published plan is read back (hubo_dynamics) as Hermite segments between consecutive plan
points, each in powers of its normalised time ``s``: :func:`cubic_power_coefficients` and
:func:`quintic_power_coefficients` are the same cubic and quintic solved in closed form, for
many segments at once. Closed form, because the quintic's inverse boundary matrix in the H_k
basis has entries up to 120 that cancel: some 1e-14 rad of error in the coefficients, which the
1/h^2 of a 10 ms segment turns into 3e-10 rad/s^2 in the accelerations (50 times the closed
form's error).
"""

import enum

import numpy as np
from numpy.polynomial import hermite_e

from .errors import PlanError


class Interpolation(enum.Enum):
    """Polynomial degree of a joint-space segment."""

    CUBIC = 3
    QUINTIC = 5

    @classmethod
    def parse(cls, value):
        """
        Return the member for ``value`` (a member, or a name such as ``'cubic'``).

        >>> Interpolation.parse('quintic') is Interpolation.QUINTIC
        True
        """
        if isinstance(value, cls):
            return value
        try:
            return cls[str(value).strip().upper()]
        except KeyError:
            names = ', '.join(m.name.lower() for m in cls)
            raise PlanError(f'unknown interpolation {value!r}: expected one of {names}') from None


def hermite_basis(x, degree, derivative=0):
    """
    Values of ``d^m/dx^m H_k(x)`` for k = 0..degree: array (n, degree + 1).

    Uses ``H_k' = k H_{k-1}`` (probabilists' Hermite polynomials).

    >>> hermite_basis([0.5], 3).tolist()
    [[1.0, 0.5, -0.75, -1.375]]
    >>> hermite_basis([0.5], 3, derivative=1).tolist()
    [[0.0, 1.0, 1.0, -2.25]]
    """
    x = np.atleast_1d(np.asarray(x, dtype=float))
    vander = hermite_e.hermevander(x, degree)
    out = np.zeros_like(vander)
    k = np.arange(degree + 1)
    factor = np.ones(degree + 1)
    for i in range(derivative):
        factor = factor * np.clip(k - i, 0, None)
    m = derivative
    out[:, m:] = vander[:, :degree + 1 - m] * factor[m:]
    return out


def _boundary_matrix(degree):
    """Rows: H_k(0), H_k(1), H_k'(0), H_k'(1) (+ H_k''(0), H_k''(1) for the quintic)."""
    ends = np.array([0.0, 1.0])
    rows = [hermite_basis(ends, degree, 0), hermite_basis(ends, degree, 1)]
    if degree == 5:
        rows.append(hermite_basis(ends, degree, 2))
    return np.vstack(rows)


_BOUNDARY_INV = {d.value: np.linalg.inv(_boundary_matrix(d.value)) for d in Interpolation}


def hermite_to_power(coefficients):
    """
    Convert coefficients (degree + 1, J) of sum_k a_k H_k(x) to the power basis sum_k c_k x^k.

    The same polynomial, written for fast evaluation (Horner / powers of x).

    >>> hermite_to_power([[3.0], [-6.0], [3.0], [-2.0]])[:, 0].tolist()  # 3x^2 - 2x^3
    [0.0, 0.0, 3.0, -2.0]
    """
    a = np.asarray(coefficients, dtype=float)
    degree = a.shape[0] - 1
    # column k = power-basis coefficients of H_k
    conv = _POWER_OF_HERMITE[degree] if degree in _POWER_OF_HERMITE else _power_of_hermite(degree)
    return conv @ a


def _power_of_hermite(degree):
    """Matrix (degree + 1, degree + 1) whose column k holds H_k in the power basis."""
    conv = np.zeros((degree + 1, degree + 1))
    for k in range(degree + 1):
        column = hermite_e.herme2poly(np.eye(degree + 1)[k])
        conv[:column.size, k] = column
    return conv


_POWER_OF_HERMITE = {d.value: _power_of_hermite(d.value) for d in Interpolation}


def power_evaluate(power, duration, t):
    """
    Evaluate positions, velocities, accelerations (each (n, J)) of a power-basis segment.

    ``power`` (degree + 1, J) are the coefficients in x = t / duration; same conventions as
    :func:`hermite_evaluate` (evaluated on [0, duration], holding outside).
    """
    c = np.asarray(power, dtype=float)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    x = np.clip(t / duration, 0.0, 1.0)[:, None]
    degree = c.shape[0] - 1
    k = np.arange(degree + 1)[:, None]
    d1 = (c * k)[1:] / duration
    d2 = (d1 * k[:-1])[1:] / duration
    q, qd, qdd = (np.broadcast_to(p[-1], (x.shape[0], c.shape[1])).copy() for p in (c, d1, d2))
    for p, out in ((c, q), (d1, qd), (d2, qdd)):
        for row in p[-2::-1]:
            out *= x
            out += row
    inside = (t >= 0.0) & (t <= duration)
    qd[~inside] = 0.0
    qdd[~inside] = 0.0
    return q, qd, qdd


def hermite_coefficients(theta0, thetaf, duration, v0=0.0, vf=0.0, acc0=0.0, accf=0.0,
                         interpolation=Interpolation.CUBIC):
    """
    Coefficients ``a`` (degree + 1, J) of theta(t) = sum_k a_k H_k(t / duration).

    ``theta0``, ``thetaf`` [rad], ``v0``, ``vf`` [rad/s], ``acc0``, ``accf`` [rad/s^2] (the
    accelerations are used by the quintic only) are scalars or length-J arrays; ``duration``
    [s] > 0. Derivatives in x are time derivatives times ``duration`` (``duration^2``).

    Worked example (report cubic, zero end velocities): theta0 = 0, thetaf = 1, t_f = 2 s gives
    a = (3, -6, 3, -2), i.e. theta = 3 - 6x + 3(x^2 - 1) - 2(x^3 - 3x) = 3x^2 - 2x^3.

    >>> hermite_coefficients(0.0, 1.0, 2.0)[:, 0].tolist()
    [3.0, -6.0, 3.0, -2.0]
    """
    interpolation = Interpolation.parse(interpolation)
    duration = float(duration)
    if not np.isfinite(duration) or duration <= 0.0:
        raise PlanError(f'segment duration must be finite and > 0 s, got {duration}')
    theta0, thetaf, v0, vf, acc0, accf = np.broadcast_arrays(
        *(np.atleast_1d(np.asarray(v, dtype=float)) for v in (theta0, thetaf, v0, vf, acc0, accf)))
    rhs = [theta0, thetaf, v0 * duration, vf * duration]
    if interpolation is Interpolation.QUINTIC:
        rhs += [acc0 * duration ** 2, accf * duration ** 2]
    return _BOUNDARY_INV[interpolation.value] @ np.vstack(rhs)


def hermite_evaluate(coefficients, duration, t):
    """
    Positions, velocities, accelerations (each (n, J)) of a Hermite segment at times ``t``.

    ``t`` [s] (n,) is measured from the segment start. On the closed interval [0, duration] the
    polynomial is evaluated (so the end velocities are returned at the ends); strictly outside
    it the segment holds its end positions with zero velocity and acceleration.

    >>> a = hermite_coefficients(0.0, 1.0, 2.0)
    >>> q, qd, qdd = hermite_evaluate(a, 2.0, [1.0])
    >>> float(q[0, 0]), float(qd[0, 0]), float(qdd[0, 0])
    (0.5, 0.75, 0.0)
    """
    return power_evaluate(hermite_to_power(coefficients), duration, t)


def cubic_power_coefficients(h, p0, v0, p1, v1):
    """
    Coefficients c_0..c_3 (4, ...) of the cubic Hermite p(s) = sum c_k s^k, s = (t - t0) / h.

    The segment of duration ``h`` [s] from position ``p0`` [rad] and velocity ``v0`` [rad/s] at
    its start t0 to ``p1``, ``v1`` at its end; the arguments broadcast (e.g. ``h`` (S, 1) and the
    others (S, J) for S segments of J joints). Velocities in s are time velocities times ``h``.

    >>> cubic_power_coefficients(2.0, 0.0, 0.0, 1.0, 0.0).tolist()  # 3 s^2 - 2 s^3
    [0.0, 0.0, 3.0, -2.0]
    """
    dp = p1 - p0
    return np.stack(np.broadcast_arrays(p0, v0 * h, 3.0 * dp - (2.0 * v0 + v1) * h,
                                        -2.0 * dp + (v0 + v1) * h))


def quintic_power_coefficients(h, p0, v0, a0, p1, v1, a1):
    """
    Coefficients c_0..c_5 (6, ...) of the quintic Hermite p(s) = sum c_k s^k, s = (t - t0) / h.

    As :func:`cubic_power_coefficients`, with the accelerations ``a0``, ``a1`` [rad/s^2] at both
    ends (accelerations in s are time accelerations times ``h^2``).

    >>> c = quintic_power_coefficients(2.0, 0.0, 0.0, 1.5, 3.0, 3.0, 1.5)  # 0.75 t^2: degree 2
    >>> np.round(c, 12).tolist()
    [0.0, 0.0, 3.0, 0.0, 0.0, 0.0]
    """
    dp = p1 - p0
    return np.stack(np.broadcast_arrays(
        p0, v0 * h, 0.5 * a0 * h * h,
        10.0 * dp - (6.0 * v0 + 4.0 * v1) * h - 0.5 * (3.0 * a0 - a1) * h * h,
        -15.0 * dp + (8.0 * v0 + 7.0 * v1) * h + 0.5 * (3.0 * a0 - 2.0 * a1) * h * h,
        6.0 * dp - 3.0 * (v0 + v1) * h - 0.5 * (a0 - a1) * h * h,
    ))
